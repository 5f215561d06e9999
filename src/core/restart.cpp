// Restart files of a run (GADGET-4's RestartFlag 1): a generation is written at the end of a
// step and made current only once every rank's file is complete; resume() reads the current one
// and puts back everything the next step uses, so the run continues bit for bit.
//
// Layout: OutputDir/restartfiles/gen_NNNNNN/restart.R.hdf5 (one file per rank; io/restart_file),
// and OutputDir/restartfiles/latest, one line "generation ranks", written under a temporary
// name and renamed after the last rank's file is complete. A run killed at any point leaves
// `latest` naming a complete generation; the previous generation is kept beside it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "gadfly/base/error.hpp"
#include "gadfly/core/simulation.hpp"
#include "gadfly/io/restart_file.hpp"
#include "gadfly/io/snapshot_writer.hpp"
#include "gadfly/log/logger.hpp"

namespace gadfly {
namespace fs = std::filesystem;

namespace {

std::string restart_root(const std::string& output_dir) {
  return (fs::path(output_dir) / "restartfiles").string();
}

std::string generation_name(long long g) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "gen_%06lld", g);
  return buf;
}

std::string rank_file(const std::string& generation_dir, int rank) {
  return generation_dir + "/restart." + std::to_string(rank) + ".hdf5";
}

template <class To, class From>
std::vector<To> converted(const std::vector<From>& v) {
  return std::vector<To>(v.begin(), v.end());
}

/// The kept tree's keys of one file, split into those of its gas and of its other particles
/// (nothing if no tree was kept).
void split_keys(const io::RunRecord& rec, std::size_t n_gas, std::vector<std::int64_t>& gas,
                std::vector<std::int64_t>& other) {
  const auto it = rec.integers.find("GravityTreeKeys");
  if (it == rec.integers.end()) return;
  const std::vector<std::int64_t>& k = it->second;
  const std::size_t g = std::min(n_gas, k.size());
  gas.insert(gas.end(), k.begin(), k.begin() + std::ptrdiff_t(g));
  other.insert(other.end(), k.begin() + std::ptrdiff_t(g), k.end());
}

}  // namespace

void Simulation::write_restart_files(const std::string& why) {
  log::ScopedTimer timer(timers_, kIo);
  const double t0 = log::wall_seconds();
  const long long gen = restart_generation_ + 1;
  const std::string root = restart_root(settings_.output_dir);
  const std::string dir = root + "/" + generation_name(gen);
  std::optional<std::string> err;
  if (comm_.is_root()) {
    std::error_code ec;
    fs::remove_all(dir, ec);  // a generation a killed run left unfinished
    fs::create_directories(dir, ec);
    if (ec) err = dir + ": cannot create the restart folder: " + ec.message();
  }
  err = comm_.agree_on_error(err);
  if (err) throw io::OutputError(*err);

  io::RunRecord rec;
  RunState state = run_;
  state.for_each_field([&](const char* name, auto& v) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>)
      rec.reals[name] = {v};
    else
      rec.integers[name] = {static_cast<std::int64_t>(v)};
  });
  rec.integers["Generation"] = {gen};
  rec.reals["Box"] = {box_.lo[0], box_.lo[1], box_.lo[2], box_.len[0], box_.len[1], box_.len[2]};
  rec.integers["BoxPeriodic"] = {box_.periodic[0], box_.periodic[1], box_.periodic[2]};
  const domain::Decomposition::State dom = decomposition_.state();
  rec.reals["DomainGrid"] = {dom.grid.lo[0],    dom.grid.lo[1],     dom.grid.lo[2],
                             dom.grid.side,     dom.grid.period[0], dom.grid.period[1],
                             dom.grid.period[2]};
  rec.integers["DomainGridShape"] = {dom.grid.dim, dom.grid.bits};
  rec.integers["DomainSplits"] = converted<std::int64_t>(dom.splits);
  std::vector<std::int64_t>& leaves = rec.integers["DomainLeaves"];
  for (const domain::TopLeaf& l : dom.leaves)
    leaves.insert(leaves.end(), {std::int64_t(l.begin), std::int64_t(l.size), std::int64_t(l.count),
                                 std::int64_t(l.weight)});
  // The kept gravity tree: its topology (a resumed run rebuilds it, then refreshes it as this
  // run would have).
  rec.integers["GravityTreeKept"] = {grav_tree_.built() ? 1 : 0};
  if (grav_tree_.built()) {
    const gravity::TreeTopology topo = grav_tree_.topology();
    rec.reals["GravityTreeCube"] = {topo.lo[0], topo.lo[1], topo.lo[2], topo.side};
    rec.integers["GravityTreeKeys"] = converted<std::int64_t>(topo.keys);
  }
  rec.integers["LogSizes"] = logs_->sizes();
  rec.reals["TimerTotals"] = timers_.totals();
  rec.texts["SchemeTotals"] = scheme_.run_totals();
  rec.texts["EntropySwitchTotals"] = entropy_switch_.run_totals();
  rec.texts["UsedParameters"] = params::format_used_values(params_);

  try {
    io::write_restart_file(rank_file(dir, comm_.rank()), particles_,
                           io::RestartOrigin{comm_.rank(), comm_.size()}, rec);
  } catch (const io::OutputError& e) {
    err = e.what();
  }
  err = comm_.agree_on_error(err);
  if (err) throw io::OutputError(*err);
  // Every rank's file is complete: make the generation current, then drop the older ones.
  if (comm_.is_root()) {
    const std::string latest = root + "/latest", tmp = io::temporary_path(latest);
    {
      std::ofstream f(tmp, std::ios::trunc);
      f << gen << " " << comm_.size() << "\n";
      if (!f.flush()) err = tmp + ": cannot write";
    }
    if (!err) {
      try {
        io::rename_into_place(tmp, latest);
      } catch (const io::OutputError& e) {
        err = e.what();
      }
    }
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(root, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("gen_", 0) == 0 && name != generation_name(gen) &&
          name != generation_name(gen - 1))
        fs::remove_all(entry.path(), ec);
    }
  }
  err = comm_.agree_on_error(err);
  if (err) throw io::OutputError(*err);
  restart_generation_ = gen;
  last_restart_wall_ = log::wall_seconds();
  log::info("RESTART: wrote " + dir + " (" + std::to_string(comm_.size()) + " file(s)) at step " +
            std::to_string(run_.step) + ", time " + log::format_g(current_time(), 10) + " (" + why +
            "), " + log::format_g(last_restart_wall_ - t0, 3) + " s");
}

void Simulation::resume() {
  const double t0 = log::wall_seconds();
  const std::string root = restart_root(settings_.output_dir);
  const std::string latest = root + "/latest";
  // Which generation is current, and how many ranks wrote it (rank 0 reads, all learn).
  std::optional<std::string> err;
  long long head[2] = {-1, 0};
  if (comm_.is_root()) {
    std::ifstream f(latest);
    if (!f)
      err = latest +
            " does not exist: OutputDir holds no complete restart files; start from the ICs "
            "(RestartFlag 0) or name the run's OutputDir";
    else if (!(f >> head[0] >> head[1]) || head[0] < 0 || head[1] < 1)
      err = latest + ": expected one line 'generation ranks'";
  }
  err = comm_.agree_on_error(err);
  if (err) throw InputError(*err);
  comm_.broadcast(head);
  const std::string dir = root + "/" + generation_name(head[0]);
  // Another number of ranks: each reads a contiguous share of the files (rank 0 the first), and
  // the run gets a new decomposition and new trees (equal to the uninterrupted run's to
  // round-off, no longer bit for bit).
  const long long writers = head[1], ranks = comm_.size();
  const bool same_ranks = writers == ranks;
  const int first_file = int(comm_.rank() * writers / ranks);
  const int end_file = int((comm_.rank() + 1) * writers / ranks);
  const std::string path = rank_file(dir, first_file < end_file ? first_file : 0);

  // Particles and the record; every check names the file. The kept tree's keys follow the
  // particles into the merged store (gas of every file first, as ParticleStore::append).
  set_column_sets();
  io::RunRecord rec;
  std::vector<std::int64_t> gas_keys, other_keys;
  try {
    if (first_file < end_file) {
      io::read_restart_file(path, particles_, &rec);
      for (int f = first_file + 1; f < end_file; ++f) {
        particles::ParticleStore more;
        more.with_pm = particles_.with_pm;
        more.with_rho_sync = particles_.with_rho_sync;
        more.with_velocity_gradient = particles_.with_velocity_gradient;
        io::RunRecord more_rec;
        io::read_restart_file(rank_file(dir, f), more, &more_rec);
        if (f == first_file + 1) split_keys(rec, particles_.n_gas(), gas_keys, other_keys);
        split_keys(more_rec, more.n_gas(), gas_keys, other_keys);
        particles_.append(more);
      }
      if (end_file > first_file + 1) {
        gas_keys.insert(gas_keys.end(), other_keys.begin(), other_keys.end());
        rec.integers["GravityTreeKeys"] = std::move(gas_keys);
      }
    } else {  // more ranks than files: no particles here, the record of the first file
      particles::ParticleStore none = particles_;
      io::read_restart_file(path, none, &rec);
      rec.integers["GravityTreeKeys"].clear();
    }
    const std::string where = "restart file '" + path + "'";
    params::ParseResult old = params::parse_text(rec.text("UsedParameters", where), where);
    if (!old.ok()) throw InputError(params::format_errors(old));
    const params::RestartCheck check = params::check_restart_changes(old.params, params_);
    if (!check.ok()) {
      std::string all;
      for (const std::string& e : check.errors) all += (all.empty() ? "" : "\n") + e;
      throw InputError(all);
    }
    if (comm_.is_root())
      for (const std::string& c : check.changes) log::info(c);
    run_.for_each_field([&](const char* name, auto& v) {
      using T = std::decay_t<decltype(v)>;
      const std::size_t n = std::is_floating_point_v<T> ? rec.real(name, where).size()
                                                        : rec.integer(name, where).size();
      if (n != 1) throw InputError(where + ": Run/" + name + " is not one value");
      if constexpr (std::is_floating_point_v<T>)
        v = rec.real(name, where)[0];
      else
        v = static_cast<T>(rec.integer(name, where)[0]);
    });
    if (rec.integer("GravityTreeKept", where).at(0) != 0 &&
        (rec.real("GravityTreeCube", where).size() != 4 ||
         rec.integer("GravityTreeKeys", where).size() != particles_.size()))
      throw InputError(where + ": the kept gravity tree's record does not fit the particles");
    rec.integer("LogSizes", where);
    const auto& b = rec.real("Box", where);
    const auto& bp = rec.integer("BoxPeriodic", where);
    for (int d = 0; d < 3; ++d) {
      box_.lo[d] = b.at(d);
      box_.len[d] = b.at(3 + d);
      box_.periodic[d] = bp.at(d) != 0;
    }
    domain::Decomposition::State dom;
    const auto& g = rec.real("DomainGrid", where);
    const auto& gs = rec.integer("DomainGridShape", where);
    dom.grid.lo = {g.at(0), g.at(1), g.at(2)};
    dom.grid.side = g.at(3);
    dom.grid.period = {g.at(4), g.at(5), g.at(6)};
    dom.grid.dim = int(gs.at(0));
    dom.grid.bits = int(gs.at(1));
    dom.splits = converted<domain::PeanoKey>(rec.integer("DomainSplits", where));
    const auto& leaves = rec.integer("DomainLeaves", where);
    for (std::size_t k = 0; k + 3 < leaves.size(); k += 4)
      dom.leaves.push_back({domain::PeanoKey(leaves[k]), domain::PeanoKey(leaves[k + 1]),
                            std::uint64_t(leaves[k + 2]), std::uint64_t(leaves[k + 3])});
    if (same_ranks) decomposition_.restore(std::move(dom));
    if (!timers_.restore_totals(rec.real("TimerTotals", where)) ||
        !scheme_.restore_run_totals(rec.text("SchemeTotals", where)) ||
        !entropy_switch_.restore_run_totals(rec.text("EntropySwitchTotals", where)))
      throw InputError(where + ": the timers or the report counters have another layout");
  } catch (const InputError& e) {
    err = e.what();
  } catch (const std::out_of_range&) {  // an array of the record shorter than it must be
    err = "restart file '" + path + "': an array of group Run is shorter than this version reads";
  }
  err = comm_.agree_on_error(err);
  if (err) throw InputError(*err);
  restart_generation_ = head[0];

  // What the run derives from the parameters and the box, as at the start; the velocities are
  // canonical already.
  err = comm_.agree_on_error(make_schedule());
  if (err) throw InputError(*err);
  if (settings_.self_gravity) set_up_periodic_gravity();
  if (settings_.comoving) set_up_cosmology(false);
  timeline_ = time::Timeline(run_.segment_begin, run_.segment_end, settings_.comoving);
  if (rec.integers.at("GravityTreeKept").at(0)) {
    gravity::TreeTopology topo;
    const auto& c = rec.reals.at("GravityTreeCube");
    topo.lo = {c.at(0), c.at(1), c.at(2)};
    topo.side = c.at(3);
    topo.keys = converted<std::uint64_t>(rec.integers.at("GravityTreeKeys"));
    const std::vector<double> xi =
        settings_.adaptive_gas_softening ? adaptive_xi() : std::vector<double>{};
    gravity::TreeSettings s = settings_.gravity;
    s.G = settings_.units.gravity_internal;
    grav_tree_.rebuild(comm_, particles_, softening_supports(), xi.empty() ? nullptr : &xi, s,
                       topo);
  }
  // The logs cut back to their lengths at the restart point, then appended to.
  err.reset();
  try {
    const std::vector<std::int64_t> sizes = rec.integers.at("LogSizes");
    logs_ = std::make_unique<log::LogFiles>(settings_.output_dir, comm_.is_root(), timers_,
                                            settings_.flush_cpu_time_diff, &sizes);
    if (comm_.is_root())
      params::write_used_values(params_, settings_.output_dir + "/parameters-usedvalues");
  } catch (const std::exception& e) {
    err = e.what();
  }
  err = comm_.agree_on_error(err);
  if (err) throw InputError(*err);
  // At a segment's end the next phase is close_segment, which the domain is not updated
  // before: decompose now (every particle is active there, so the tree is rebuilt anyway).
  if (!same_ranks && at_segment_end()) {
    grav_tree_.clear();
    decomposition_.decompose(comm_, box_, particles_);
  }
  if (!same_ranks)  // otherwise the decomposition follows at the first rebuild of the tree
    log::info("RESTART: the files were written by " + std::to_string(writers) +
              " rank(s), this run has " + std::to_string(ranks) +
              " (each reads a contiguous share of them): a new domain decomposition follows at "
              "the next rebuild of the trees, and "
              "the run goes on equal to an uninterrupted one to round-off, not bit for bit");
  log::info("RESTART: resumed from " + dir + " at step " + std::to_string(run_.step) + ", time " +
            log::format_g(current_time(), 10) + " (" +
            std::to_string(comm_.sum(static_cast<long long>(particles_.size()))) + " particles, " +
            log::format_g(log::wall_seconds() - t0, 3) + " s)");
}

}  // namespace gadfly
