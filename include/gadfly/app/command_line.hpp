/// @file command_line.hpp  The command line of gadfly (GADGET-4 style: PARAMFILE [RestartFlag
/// [N]]).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace gadfly::app {

/// What the command line asks for.
enum class Action { Run, Help, Version, Config, ParameterDoc };

/// Parsed command line.
struct CommandLine {
  Action action = Action::Run;
  std::string parameter_file;
  int restart_flag = 0;      ///< 0: from ICs; 1: from restart files; 2: from a snapshot
  int snapshot_number = -1;  ///< RestartFlag 2: the snapshot NNN to start from
  bool overwrite = false;    ///< --overwrite: allow starting over an existing run
};

/// Parse argv; throws InputError naming the argument, what was found and what was expected.
CommandLine parse_command_line(const std::vector<std::string>& args);
/// The usage text of --help.
std::string usage_text();

}  // namespace gadfly::app
