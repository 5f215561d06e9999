// gadfly entry point: command line, parameters, then the Simulation (DESIGN.md section 1).
//
// Bad input (command line, parameter file, ICs) is detected on every rank together, so rank 0
// prints one message and every rank exits with status 1; nothing is written to OutputDir before
// the parameters and the ICs have been checked.
#include <fstream>
#include <iostream>
#include <sstream>

#include "gadfly/app/command_line.hpp"
#include "gadfly/base/config_info.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/base/memory.hpp"
#include "gadfly/base/threads.hpp"
#include "gadfly/build_config.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/git_hash.hpp"
#include "gadfly/io/snapshot_writer.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/params/parameters.hpp"

namespace {
using namespace gadfly;

// Rank 0 reads and checks the parameter file; the other ranks parse the text it broadcasts.
params::ParameterSet read_parameters(const mpi::Communicator& comm, const std::string& path) {
  std::optional<std::string> err;
  std::string text;
  if (comm.is_root()) {
    params::ParseResult r = params::parse_file(path);
    if (!r.ok()) {
      err = params::format_errors(r);
    } else {
      std::ifstream in(path, std::ios::binary);
      std::ostringstream ss;
      ss << in.rdbuf();
      text = ss.str();
    }
  }
  err = comm.agree_on_error(err);
  if (err) throw InputError(*err);
  comm.broadcast(text);
  params::ParseResult r = params::parse_text(text, path);
  if (!r.ok()) throw InputError(params::format_errors(r));  // cannot differ from rank 0
  return std::move(r.params);
}

void print_banner(const mpi::Communicator& comm) {
  std::ostringstream b;
  b << "gadfly " << config::kVersion << " (git " << config::kGitHash << "), " << comm.size()
    << " MPI rank" << (comm.size() > 1 ? "s" : "") << " x " << threads::count() << " thread"
    << (threads::count() > 1 ? "s" : "") << " (OMP_NUM_THREADS)\nconfiguration:\n";
  for (const auto& [name, value] : build_configuration()) b << "  " << name << "=" << value << "\n";
  log::info(b.str());
  const int cores = threads::cores_available();
  if (comm.any(cores > 0 && cores < threads::count()))
    log::warning("THREADS: a rank may run on fewer cores than its " +
                 std::to_string(threads::count()) +
                 " threads (its CPU affinity; mpirun binds each rank to one core by default): "
                 "the threads then share the cores. Bind each rank to as many cores as threads, "
                 "e.g. mpirun --map-by slot:PE=" +
                 std::to_string(threads::count()) + ", or use --bind-to none");
}

int run(const mpi::Communicator& comm, const std::vector<std::string>& args) {
  const app::CommandLine cl = app::parse_command_line(args);
  switch (cl.action) {
    case app::Action::Help:
      log::info(app::usage_text());
      return 0;
    case app::Action::Version:
      log::info("gadfly " + std::string(config::kVersion) + " (git " +
                std::string(config::kGitHash) + ")");
      return 0;
    case app::Action::Config:
      log::info(format_build_configuration());
      return 0;
    case app::Action::ParameterDoc:
      log::info(params::schema_markdown());
      return 0;
    case app::Action::Run:
      break;
  }
  params::ParameterSet p = read_parameters(comm, cl.parameter_file);
  print_banner(comm);
  log::info("parameters (" + cl.parameter_file + "):\n" + params::format_used_values(p));
  Simulation sim(comm, std::move(p), cl.overwrite);
  if (cl.restart_flag == 1) {
    sim.resume();
  } else {
    if (cl.restart_flag == 2) sim.start_from_snapshot(cl.snapshot_number);
    sim.read_initial_conditions();
    sim.begin_run();
  }
  sim.run();
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  gadfly::memory::keep_freed_memory();  // before the allocations it is for
  gadfly::mpi::Environment env(&argc, &argv);
  gadfly::threads::configure_from_environment();
  gadfly::mpi::Communicator comm;
  gadfly::log::set_rank(comm.rank(), comm.size());
  std::vector<std::string> args(argv, argv + argc);
  try {
    return run(comm, args);
  } catch (const gadfly::InputError& e) {
    // Thrown on every rank together: one message from rank 0, exit 1 everywhere.
    if (comm.is_root()) std::cerr << "gadfly: error: " << e.what() << std::endl;
  } catch (const gadfly::RunError& e) {
    if (comm.is_root()) std::cerr << "gadfly: run stopped: " << e.what() << std::endl;
  } catch (const gadfly::io::OutputError& e) {
    if (comm.is_root()) std::cerr << "gadfly: output failed: " << e.what() << std::endl;
  } catch (const std::exception& e) {
    // Not collective: this rank alone knows; abort all ranks.
    GADFLY_FATAL(std::string("unexpected error: ") + e.what());
  }
  return 1;
}
