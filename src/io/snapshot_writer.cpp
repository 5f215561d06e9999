// Snapshot writer: GADGET profile of formats.md 1.9, serial HDF5 coordinated across ranks.
#include "gadfly/io/snapshot_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "gadfly/base/config_info.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/build_config.hpp"
#include "gadfly/git_hash.hpp"
#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/particles/field_registry.hpp"

namespace gadfly::io {
namespace {

namespace fs = std::filesystem;
using Counts = std::array<std::uint64_t, kNumTypes>;

constexpr std::size_t kStageBytes = std::size_t(32) << 20;  // staging buffer per write call
constexpr const char* kCodeName = "gadfly";

std::string three_digits(int n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%03d", n);
  return buf;
}

std::uint64_t share_begin(std::uint64_t n, std::uint64_t k, std::uint64_t parts) {
  return (n / parts) * k + ((n % parts) * k) / parts;
}

// Who holds which rows: every rank computes the same plan from the allgathered counts.
struct Plan {
  int ranks = 1, files = 1;
  Counts total{};
  std::vector<Counts> rank_begin;  // [r][t]: first global type-t index of rank r (size P+1)
  std::vector<Counts> file_begin;  // [k][t]: first global type-t index of file k (size F+1)
  /// Rows of type t that rank r holds in file k: global [a, b).
  std::pair<std::uint64_t, std::uint64_t> piece(int r, int k, int t) const {
    const std::uint64_t a = std::max(rank_begin[r][t], file_begin[k][t]);
    const std::uint64_t b = std::min(rank_begin[r + 1][t], file_begin[k + 1][t]);
    return {a, std::max(a, b)};
  }
  bool contributes(int r, int k) const {
    for (int t = 0; t < kNumTypes; ++t) {
      auto [a, b] = piece(r, k, t);
      if (b > a) return true;
    }
    return false;
  }
  Counts in_file(int k) const {
    Counts c{};
    for (int t = 0; t < kNumTypes; ++t) c[t] = file_begin[k + 1][t] - file_begin[k][t];
    return c;
  }
};

Plan make_plan(const mpi::Communicator& comm, const particles::ParticleStore& p, int files) {
  Plan plan;
  plan.ranks = comm.size();
  plan.files = files;
  const std::vector<Counts> all = comm.allgather(p.count_by_type());
  plan.rank_begin.assign(plan.ranks + 1, Counts{});
  for (int r = 0; r < plan.ranks; ++r)
    for (int t = 0; t < kNumTypes; ++t)
      plan.rank_begin[r + 1][t] = plan.rank_begin[r][t] + all[r][t];
  plan.total = plan.rank_begin[plan.ranks];
  plan.file_begin.assign(files + 1, Counts{});
  for (int k = 0; k <= files; ++k)
    for (int t = 0; t < kNumTypes; ++t)
      plan.file_begin[k][t] = share_begin(plan.total[t], k, files);
  return plan;
}

bool writes_field(const particles::FieldInfo& f, int type, const SnapshotSpec& spec) {
  const bool asked = f.in_snapshot ||
                     std::find(spec.optional_fields.begin(), spec.optional_fields.end(), f.name) !=
                         spec.optional_fields.end();
  return asked && (!f.gas_only || type == 0);
}

// ---- file creation: header, groups, full-size datasets, /Parameters, /Config --------------

struct HeaderValues {
  Counts this_file{};
  Counts total{};
  std::array<double, kNumTypes> mass_table{};
  std::optional<double> time_gyr;
  bool double_precision = true;
};

void write_u32_array(hid_t loc, const std::string& name, const std::array<std::uint32_t, 6>& v) {
  h5::write_attribute_array(loc, name, H5T_STD_U32LE, H5T_NATIVE_UINT32, v.data(), v.size());
}

void write_header(hid_t file, const SnapshotSpec& spec, const HeaderValues& hv) {
  h5::H5Handle g = h5::create_group(file, "Header");
  const hid_t h = g.get();
  h5::write_attribute_array(h, "NumPart_ThisFile", H5T_STD_U64LE, H5T_NATIVE_UINT64,
                            hv.this_file.data(), kNumTypes);
  std::array<std::uint32_t, 6> low{}, high{}, entropy{};
  for (int t = 0; t < kNumTypes; ++t) {
    low[t] = static_cast<std::uint32_t>(hv.total[t] & 0xffffffffULL);
    high[t] = static_cast<std::uint32_t>(hv.total[t] >> 32);
  }
  write_u32_array(h, "NumPart_Total", low);
  write_u32_array(h, "NumPart_Total_HighWord", high);
  h5::write_attribute_array(h, "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, hv.mass_table.data(),
                            kNumTypes);
  h5::write_attribute(h, "Time", spec.time);
  h5::write_attribute(h, "Redshift", spec.redshift);
  // yt needs a scalar BoxSize; for a non-cubic box it is the largest side (DESIGN.md 10).
  h5::write_attribute(h, "BoxSize", spec.box.any_periodic() ? spec.box.max_side() : 0.0);
  h5::write_attribute(h, "NumFilesPerSnapshot", spec.num_files);
  h5::write_attribute(h, "Omega0", spec.omega0);
  // yt takes a run for cosmological iff OmegaLambda != 0 (formats.md 1.5).
  h5::write_attribute(h, "OmegaLambda", spec.comoving ? spec.omega_lambda : 0.0);
  h5::write_attribute(h, "OmegaBaryon", spec.omega_baryon);
  h5::write_attribute(h, "HubbleParam", spec.hubble_param);
  for (const char* flag :
       {"Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals", "Flag_Feedback"})
    h5::write_attribute(h, flag, 0);
  h5::write_attribute(h, "Flag_DoublePrecision", hv.double_precision ? 1 : 0);
  h5::write_attribute(h, "Flag_IC_Info", spec.flag_ic_info);
  write_u32_array(h, "Flag_Entropy_ICs", entropy);  // snapshots always hold u, not entropy
  if (hv.time_gyr) h5::write_attribute(h, "Time_GYR", *hv.time_gyr);
  // Our own identification; never "Code", which yt's frontend detection inspects.
  h5::write_attribute_string(h, "Code_Name", kCodeName);
  h5::write_attribute_string(h, "Code_Version", std::string(config::kVersion));
  h5::write_attribute_string(h, "Git_commit", std::string(config::kGitHash));
}

void write_attribute_value(hid_t loc, const Attribute& a) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>)
          h5::write_attribute_string(loc, a.name, v);
        else
          h5::write_attribute(loc, a.name, v);
      },
      a.value);
}

bool has_name(const std::vector<Attribute>& v, const std::string& name) {
  return std::any_of(v.begin(), v.end(), [&](const Attribute& a) { return a.name == name; });
}

void write_parameters(hid_t file, const SnapshotSpec& spec, const HeaderValues& hv) {
  h5::H5Handle g = h5::create_group(file, "Parameters");
  std::vector<Attribute> attrs = spec.parameters;
  // Values readers look for here (yt merges /Parameters over the header; pynbody reads only
  // /Parameters when it exists), added when the caller's parameter set lacks them.
  auto add_missing = [&attrs](const std::string& name, Attribute::Value v) {
    if (!has_name(attrs, name)) attrs.push_back(Attribute{name, std::move(v)});
  };
  add_missing("Omega0", spec.omega0);
  add_missing("OmegaLambda", spec.omega_lambda);
  add_missing("OmegaBaryon", spec.omega_baryon);
  add_missing("HubbleParam", spec.hubble_param);
  add_missing("ComovingIntegrationOn", static_cast<long long>(spec.comoving ? 1 : 0));
  add_missing("UnitLength_in_cm", spec.units.length_cm);
  add_missing("UnitMass_in_g", spec.units.mass_g);
  add_missing("UnitVelocity_in_cm_per_s", spec.units.velocity_cm_s);
  for (Attribute& a : attrs) {
    if (a.name == "BoxSize") a.value = std::vector<double>{};  // replaced below
    // A non-zero OmegaLambda would make yt treat a non-comoving run as cosmological.
    if (a.name == "OmegaLambda" && !spec.comoving) a.value = 0.0;
  }
  attrs.erase(std::remove_if(attrs.begin(), attrs.end(),
                             [](const Attribute& a) { return a.name == "BoxSize"; }),
              attrs.end());
  // yt merges /Parameters over the header and needs a scalar BoxSize (GADGET-4 writes one):
  // the largest side there, the three sides of a non-cubic box in BoxSizeSides.
  attrs.push_back(Attribute{"BoxSize", spec.box.any_periodic() ? spec.box.max_side() : 0.0});
  attrs.push_back(Attribute{
      "BoxSizeSides", std::vector<double>{spec.box.len[0], spec.box.len[1], spec.box.len[2]}});
  if (hv.time_gyr) {
    attrs.erase(std::remove_if(attrs.begin(), attrs.end(),
                               [](const Attribute& a) { return a.name == "Time_GYR"; }),
                attrs.end());
    attrs.push_back(Attribute{"Time_GYR", *hv.time_gyr});
  }
  for (const Attribute& a : attrs) write_attribute_value(g.get(), a);
}

void write_config(hid_t file, const SnapshotSpec& spec) {
  h5::H5Handle g = h5::create_group(file, "Config");
  for (const Attribute& a : spec.config) write_attribute_value(g.get(), a);
}

void write_dataset_attributes(hid_t dset, const particles::FieldInfo& f, const SnapshotSpec& spec) {
  const particles::UnitExponents& u = f.units;
  // GADGET-4 writes a_scaling = h_scaling = 0 for non-comoving runs; pynbody relies on it.
  const double a = spec.comoving ? u.a : 0.0;
  const double h = spec.comoving ? u.h : 0.0;
  const double to_cgs = std::pow(spec.units.length_cm, u.length) *
                        std::pow(spec.units.mass_g, u.mass) *
                        std::pow(spec.units.velocity_cm_s, u.velocity);
  h5::write_attribute(dset, "a_scaling", a);
  h5::write_attribute(dset, "h_scaling", h);
  h5::write_attribute(dset, "length_scaling", u.length);
  h5::write_attribute(dset, "mass_scaling", u.mass);
  h5::write_attribute(dset, "velocity_scaling", u.velocity);
  h5::write_attribute(dset, "to_cgs", to_cgs);
  // SWIFT base units: L^l M^m V^v = M^m L^(l+v) t^(-v); 1-element float32 arrays.
  auto swift = [dset](const char* name, double v) {
    const float x = static_cast<float>(v);
    h5::write_attribute_array(dset, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, &x, 1);
  };
  swift("U_M exponent", u.mass);
  swift("U_L exponent", u.length + u.velocity);
  swift("U_t exponent", -u.velocity);
  swift("U_I exponent", 0);
  swift("U_T exponent", 0);
  swift("h-scale exponent", h);
  swift("a-scale exponent", a);
  h5::write_attribute_array(dset,
                            "Conversion factor to CGS (not including cosmological corrections)",
                            H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &to_cgs, 1);
  h5::write_attribute_string(dset, "Description", f.description);
}

void create_snapshot_file(const std::string& tmp, const SnapshotSpec& spec, const Plan& plan, int k,
                          HeaderValues hv, particles::ParticleStore& p) {
  h5::H5Handle file = h5::create_file(tmp);
  hv.this_file = plan.in_file(k);
  write_header(file.get(), spec, hv);
  for (int t = 0; t < kNumTypes; ++t) {
    if (hv.this_file[t] == 0) continue;  // GADGET: groups only for types present in this file
    h5::H5Handle g = h5::create_group(file.get(), "PartType" + std::to_string(t));
    for (const particles::FieldInfo& f : particles::field_registry()) {
      if (!writes_field(f, t, spec)) continue;
      const particles::ColumnView col = f.column(p);
      h5::H5Handle d = h5::create_dataset(g.get(), f.name, h5::file_type(col.element),
                                          hv.this_file[t], col.components);
      write_dataset_attributes(d.get(), f, spec);
    }
  }
  write_parameters(file.get(), spec, hv);
  write_config(file.get(), spec);
  h5::close_file(file, tmp);
}

// ---- rows of this rank into file k --------------------------------------------------------

void write_rows_of_rank(const std::string& tmp, const SnapshotSpec& spec, const Plan& plan,
                        int rank, int k,
                        const std::array<std::vector<std::size_t>, kNumTypes>& local_index,
                        particles::ParticleStore& p) {
  h5::H5Handle file = h5::open_file(tmp, true);
  std::vector<char> stage;
  for (int t = 0; t < kNumTypes; ++t) {
    auto [a, b] = plan.piece(rank, k, t);
    if (b <= a) continue;
    const std::uint64_t file_row0 = a - plan.file_begin[k][t];
    const std::uint64_t local0 = a - plan.rank_begin[rank][t];
    h5::H5Handle g = h5::open_group(file.get(), "PartType" + std::to_string(t));
    for (const particles::FieldInfo& f : particles::field_registry()) {
      if (!writes_field(f, t, spec)) continue;
      const particles::ColumnView col = f.column(p);
      const std::size_t row_bytes = h5::element_size(col.element) * col.components;
      const std::uint64_t chunk = std::max<std::uint64_t>(1, kStageBytes / row_bytes);
      h5::H5Handle d = h5::open_dataset(g.get(), f.name);
      for (std::uint64_t r0 = 0; r0 < b - a; r0 += chunk) {
        const std::uint64_t n = std::min(chunk, b - a - r0);
        stage.resize(n * row_bytes);
        const char* src = static_cast<const char*>(col.data);
        for (std::uint64_t j = 0; j < n; ++j)
          std::memcpy(stage.data() + j * row_bytes,
                      src + local_index[t][local0 + r0 + j] * row_bytes, row_bytes);
        if (f.name == "Velocities" && spec.velocity_factor != 1) {
          if (col.element != particles::ElementType::Float64)
            throw std::logic_error("Velocities: only double columns are scaled");
          double* v = reinterpret_cast<double*>(stage.data());
          for (std::uint64_t j = 0; j < n * col.components; ++j) v[j] *= spec.velocity_factor;
        }
        h5::write_rows(d.get(), h5::native_type(col.element), stage.data(), file_row0 + r0, n,
                       col.components);
      }
    }
  }
  h5::close_file(file, tmp);
}

std::optional<std::string> run_guarded(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace

std::string snapshot_path(const SnapshotSpec& spec, int k) {
  const std::string nnn = three_digits(spec.number);
  const fs::path dir(spec.output_dir);
  if (spec.num_files <= 1) return (dir / (spec.base + "_" + nnn + ".hdf5")).string();
  return (dir / ("snapdir_" + nnn) / (spec.base + "_" + nnn + "." + std::to_string(k) + ".hdf5"))
      .string();
}

std::string snapshot_temp_path(const SnapshotSpec& spec, int k) {
  return temporary_path(snapshot_path(spec, k));
}

std::string temporary_path(const std::string& final_path) {
  const fs::path f(final_path);
  return (f.parent_path() / ("." + f.filename().string() + ".tmp")).string();
}

void rename_into_place(const std::string& tmp, const std::string& final_path) {
  if (std::rename(tmp.c_str(), final_path.c_str()) != 0)
    throw OutputError("cannot rename '" + tmp + "' to '" + final_path +
                      "': " + std::strerror(errno));
}

std::vector<Attribute> build_config_attributes() {
  // GADGET-4 convention: NAME=value options as numbers where they are numbers, else strings.
  std::vector<Attribute> c;
  for (const auto& [name, value] : build_configuration()) {
    char* end = nullptr;
    const long long n = std::strtoll(value.c_str(), &end, 10);
    if (!value.empty() && *end == '\0') {
      c.push_back({name, n});
      continue;
    }
    const double x = std::strtod(value.c_str(), &end);
    if (!value.empty() && *end == '\0')
      c.push_back({name, x});
    else
      c.push_back({name, value});
  }
  return c;
}

void write_snapshot(const mpi::Communicator& comm, const SnapshotSpec& spec,
                    particles::ParticleStore& p) {
  h5::silence_hdf5_errors();
  // Spec problems are identical on every rank, so throwing here needs no agreement.
  if (spec.num_files < 1)
    throw InputError("NumFilesPerSnapshot = " + std::to_string(spec.num_files) + "; expected >= 1");
  if (spec.base.empty() || spec.base.find_first_of("./") != std::string::npos)
    throw InputError("SnapshotFileBase = '" + spec.base +
                     "' must be a non-empty name without '.' or '/' (readers split names at dots)");
  for (const Attribute& a : spec.config)
    if (a.name == "VORONOI" || a.name == "AMR")
      throw std::logic_error("/Config must not contain " + a.name +
                             " (yt and pynbody would pick their AREPO readers)");
  for (const Attribute& a : spec.config)
    if (a.name.empty()) throw std::logic_error("/Config attribute without a name");

  const Plan plan = make_plan(comm, p, spec.num_files);
  const int nranks = comm.size(), me = comm.rank();

  // Header values that need reductions: per-type constant masses, precision flag.
  HeaderValues hv;
  hv.total = plan.total;
  std::array<double, kNumTypes> mmin, mmax;
  mmin.fill(std::numeric_limits<double>::infinity());
  mmax.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int t = p.type[i];
    mmin[t] = std::min(mmin[t], p.mass[i]);
    mmax[t] = std::max(mmax[t], p.mass[i]);
  }
  comm.allreduce(mmin.data(), kNumTypes, mpi::Op::Min);
  comm.allreduce(mmax.data(), kNumTypes, mpi::Op::Max);
  // formats.md 1.9: MassTable holds a type's mass only if all its particles share it; the
  // Masses dataset is written anyway.
  for (int t = 0; t < kNumTypes; ++t)
    hv.mass_table[t] = plan.total[t] > 0 && mmin[t] == mmax[t] ? mmin[t] : 0.0;
  for (const particles::FieldInfo& f : particles::field_registry())
    if (f.in_snapshot && f.column(p).element == particles::ElementType::Float32)
      hv.double_precision = false;
  if (spec.time_gyr)
    hv.time_gyr = spec.time_gyr;
  else if (!spec.comoving)
    hv.time_gyr = spec.time * spec.units.time_gyr();

  std::array<std::vector<std::size_t>, kNumTypes> local_index;
  for (std::size_t i = 0; i < p.size(); ++i) local_index[p.type[i]].push_back(i);

  std::vector<int> my_files;  // files this rank creates and renames
  for (int k = me; k < spec.num_files; k += nranks) my_files.push_back(k);
  auto remove_temps = [&] {
    for (int k : my_files) {
      std::error_code ec;
      fs::remove(snapshot_temp_path(spec, k), ec);
    }
  };
  auto agree = [&](const std::optional<std::string>& local, bool cleanup) {
    if (auto e = comm.agree_on_error(local)) {
      if (cleanup) remove_temps();
      throw OutputError("snapshot " + three_digits(spec.number) + ": " + *e);
    }
  };

  // Phase 0: the directory (snapdir_NNN for multi-file snapshots).
  std::optional<std::string> err;
  if (comm.is_root())
    err = run_guarded([&] {
      const fs::path dir = fs::path(snapshot_path(spec, 0)).parent_path();
      std::error_code ec;
      if (!dir.empty()) fs::create_directories(dir, ec);
      if (ec) throw OutputError("cannot create directory '" + dir.string() + "': " + ec.message());
    });
  agree(err, false);

  // Phase 1: creators write headers and allocate every dataset at full size.
  err = run_guarded([&] {
    for (int k : my_files) create_snapshot_file(snapshot_temp_path(spec, k), spec, plan, k, hv, p);
  });
  agree(err, true);

  // Phase 2: rank r writes into file k in turn c, where r is the c-th contributor of file k, so
  // no file is open in two processes at once while different files are written concurrently.
  // MaxFilesWithConcurrentIO splits each turn into groups of files.
  std::vector<std::vector<int>> contributors(spec.num_files);
  std::size_t turns = 0;
  for (int k = 0; k < spec.num_files; ++k) {
    for (int r = 0; r < nranks; ++r)
      if (plan.contributes(r, k)) contributors[k].push_back(r);
    turns = std::max(turns, contributors[k].size());
  }
  const int groups = spec.max_concurrent_io > 0
                         ? (spec.num_files + spec.max_concurrent_io - 1) / spec.max_concurrent_io
                         : 1;
  for (std::size_t turn = 0; turn < turns; ++turn)
    for (int group = 0; group < groups; ++group) {
      err = run_guarded([&] {
        for (int k = group; k < spec.num_files; k += groups) {
          if (turn >= contributors[k].size() || contributors[k][turn] != me) continue;
          if (spec.before_write_rows) spec.before_write_rows(k);
          write_rows_of_rank(snapshot_temp_path(spec, k), spec, plan, me, k, local_index, p);
        }
      });
      agree(err, true);
    }

  // Phase 3: complete files get their final names (rename replaces an older file atomically).
  err = run_guarded([&] {
    for (int k : my_files) {
      rename_into_place(snapshot_temp_path(spec, k), snapshot_path(spec, k));
    }
  });
  agree(err, true);
}

}  // namespace gadfly::io
