#include "gadfly/app/command_line.hpp"

#include "gadfly/base/error.hpp"

namespace gadfly::app {

std::string usage_text() {
  return "usage: gadfly [--overwrite] PARAMFILE [RestartFlag [N]]\n"
         "       gadfly --config | --print-parameter-doc | --version | --help\n"
         "\n"
         "  PARAMFILE              GADGET-style parameter file (docs/parameters.md)\n"
         "  RestartFlag            0 = start from the initial conditions (default);\n"
         "                         1 = resume from the restart files in OutputDir;\n"
         "                         2 N = start from snapshot N of OutputDir (its particles at\n"
         "                         its time; later snapshots are numbered from N + 1)\n"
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
  if (positional.size() > 3 || (positional.size() == 3 && positional[1] != "2"))
    throw InputError("command line: unexpected argument '" + positional.back() +
                     "': expected gadfly PARAMFILE [RestartFlag], or PARAMFILE 2 N");
  cl.parameter_file = positional[0];
  if (positional.size() >= 2) {
    const std::string& f = positional[1];
    if (f != "0" && f != "1" && f != "2")
      throw InputError("command line: RestartFlag '" + f + "': expected 0, 1 or 2");
    cl.restart_flag = f[0] - '0';
    if (cl.restart_flag == 2) {
      const std::string n = positional.size() == 3 ? positional[2] : "";
      const bool digits =
          !n.empty() && n.size() <= 9 && n.find_first_not_of("0123456789") == std::string::npos;
      if (!digits)
        throw InputError(
            "command line: RestartFlag 2 needs the snapshot number: expected "
            "gadfly PARAMFILE 2 N with N >= 0" +
            (n.empty() ? std::string() : ", found '" + n + "'"));
      cl.snapshot_number = std::stoi(n);
    }
  }
  return cl;
}

}  // namespace gadfly::app
