#include "gadfly/app/command_line.hpp"

#include "gadfly/base/error.hpp"

namespace gadfly::app {

std::string usage_text() {
  return "usage: gadfly [--overwrite] PARAMFILE [RestartFlag]\n"
         "       gadfly --config | --print-parameter-doc | --version | --help\n"
         "\n"
         "  PARAMFILE              GADGET-style parameter file (docs/parameters.md)\n"
         "  RestartFlag            0 = start from the initial conditions (default);\n"
         "                         1 = resume from the restart files in OutputDir\n"
         "                         (2 = restart from a snapshot is not available yet)\n"
         "  --overwrite            start from the ICs even if OutputDir holds restart files\n"
         "  --config               print the compile-time configuration of this binary\n"
         "  --print-parameter-doc  print the parameter reference (Markdown)\n"
         "  --version              print the version and git hash\n";
}

CommandLine parse_command_line(const std::vector<std::string>& args) {
  CommandLine cl;
  std::vector<std::string> positional;
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (a == "--help" || a == "-h") {
      cl.action = Action::Help;
      return cl;
    } else if (a == "--version") {
      cl.action = Action::Version;
      return cl;
    } else if (a == "--config") {
      cl.action = Action::Config;
      return cl;
    } else if (a == "--print-parameter-doc") {
      cl.action = Action::ParameterDoc;
      return cl;
    } else if (a == "--overwrite") {
      cl.overwrite = true;
    } else if (a.size() > 1 && a[0] == '-') {
      throw InputError("command line: unknown option '" + a +
                       "': expected --overwrite, --config, --print-parameter-doc, --version or "
                       "--help (see gadfly --help)");
    } else {
      positional.push_back(a);
    }
  }
  if (positional.empty())
    throw InputError(
        "command line: missing parameter file: expected gadfly PARAMFILE "
        "[RestartFlag] (see gadfly --help)");
  if (positional.size() > 2)
    throw InputError("command line: unexpected argument '" + positional[2] +
                     "': expected gadfly PARAMFILE [RestartFlag]");
  cl.parameter_file = positional[0];
  if (positional.size() == 2) {
    const std::string& f = positional[1];
    if (f != "0" && f != "1" && f != "2")
      throw InputError("command line: RestartFlag '" + f + "': expected 0, 1 or 2");
    cl.restart_flag = f[0] - '0';
    if (cl.restart_flag == 2)
      throw InputError(
          "command line: RestartFlag 2 (start from a snapshot) is not implemented "
          "yet: expected 0 (start from the ICs) or 1 (resume from restart files)");
  }
  return cl;
}

}  // namespace gadfly::app
