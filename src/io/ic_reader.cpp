// Collective IC reading: balanced shares per type, validation agreed on by all ranks, global
// duplicate-ID detection by hash partitioning, periodic wrapping. The file format (HDF5, or
// GADGET's legacy binary formats 1 and 2 in ic_binary.cpp) only changes how the header is found
// (phase A) and how one piece of rows is read (read_hdf5_piece, read_binary_rows); completion
// from MassTable, the value checks and everything after are shared.
#include "gadfly/io/ic_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include "byte_text.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/log/logger.hpp"
#include "gadfly/particles/field_registry.hpp"
#include "ic_binary.hpp"
#include "ic_layout.hpp"

namespace gadfly::io {
namespace {

using detail::fmt;
using detail::quoted;
using particles::ElementType;
using particles::FieldInfo;

constexpr double kBoxTolerance = 1e-10;  // relative agreement of two BoxSize sources

// First index of the balanced share of n items for rank r of p: floor(n r / p), without
// overflowing n * r.
std::uint64_t share_begin(std::uint64_t n, int r, int p) {
  const auto pr = static_cast<std::uint64_t>(p);
  const auto rr = static_cast<std::uint64_t>(r);
  return (n / pr) * rr + ((n % pr) * rr) / pr;
}

// One contiguous run of rows of one type in one file that this rank reads.
struct Piece {
  int file = 0;
  int type = 0;
  std::uint64_t row0 = 0;       // first row in the file's PartType<type> datasets
  std::uint64_t n = 0;          // rows
  std::uint64_t file_rows = 0;  // NumPart_ThisFile[type] of the file
  std::size_t offset = 0;       // first index in the local store
};

std::string where(const std::string& file, int type, const std::string& dataset) {
  return "IC file " + quoted(file) + ": PartType" + std::to_string(type) + "/" + dataset;
}

// A field of a piece as the format names it: PartType1/Masses (HDF5) or "MASS block, type 1".
std::string where(int format, const std::string& file, int type, const std::string& field) {
  if (format == 3) return where(file, type, field);
  return "IC file " + quoted(file) + ": " + detail::binary_label_of_field(field) + " block (" +
         field + "), type " + std::to_string(type);
}

std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

bool is_float(ElementType e) {
  return e == ElementType::Float64 || e == ElementType::Float32;
}

template <class T>
double value_at(const void* data, std::size_t i) {
  return static_cast<double>(static_cast<const T*>(data)[i]);
}
double float_at(const particles::ColumnView& c, std::size_t i) {
  return c.element == ElementType::Float64 ? value_at<double>(c.data, i)
                                           : value_at<float>(c.data, i);
}

// Read one registry field of a piece into the store; returns false if the dataset is absent.
bool read_field(hid_t group, const std::string& file, const Piece& pc, const FieldInfo& f,
                particles::ParticleStore& store) {
  if (!h5::has_object(group, f.name)) return false;
  particles::ColumnView col = f.column(store);
  h5::H5Handle dset = h5::open_dataset(group, f.name);
  h5::ObjectShape s = h5::dataset_shape(dset.get());
  std::vector<hsize_t> expected{pc.file_rows};
  if (col.components > 1) expected.push_back(static_cast<hsize_t>(col.components));
  if (s.dims != expected)
    throw InputError(where(file, pc.type, f.name) + " has shape " + shape_text(s.dims) +
                     "; expected " + shape_text(expected) + " (NumPart_ThisFile[" +
                     std::to_string(pc.type) + "] = " + std::to_string(pc.file_rows) + ")");
  if (s.type_class != H5T_FLOAT && s.type_class != H5T_INTEGER)
    throw InputError(where(file, pc.type, f.name) + " is neither a float nor an integer dataset");
  const std::size_t esize = h5::element_size(col.element);
  char* dst = static_cast<char*>(col.data) + pc.offset * col.components * esize;
  if (col.element == ElementType::UInt64) {
    if (s.type_class != H5T_INTEGER)
      throw InputError(where(file, pc.type, f.name) +
                       " holds floating-point values; expected "
                       "integers (uint32 or uint64)");
    if (s.is_signed) {
      // HDF5 would clip negative values to 0 when converting to unsigned; read signed to see them.
      std::vector<long long> tmp(pc.n * col.components);
      h5::read_rows(dset.get(), H5T_NATIVE_LLONG, tmp.data(), pc.row0, pc.n, col.components);
      for (std::size_t i = 0; i < tmp.size(); ++i)
        if (tmp[i] < 0)
          throw InputError(where(file, pc.type, f.name) + " row " +
                           std::to_string(pc.row0 + i / col.components) + " holds " +
                           std::to_string(tmp[i]) + "; expected a value >= 0");
      std::memcpy(dst, tmp.data(), tmp.size() * sizeof(long long));
      return true;
    }
  }
  h5::read_rows(dset.get(), h5::native_type(col.element), dst, pc.row0, pc.n, col.components);
  return true;
}

// Value checks of one piece after all its fields are in the store.
void check_piece(int format, const std::string& file, const Piece& pc,
                 const std::set<std::string>& read, particles::ParticleStore& store,
                 bool entropy_ics) {
  for (const FieldInfo& f : particles::field_registry()) {
    if (read.count(f.name) == 0) continue;
    particles::ColumnView col = f.column(store);
    if (!is_float(col.element)) continue;
    for (std::uint64_t i = 0; i < pc.n; ++i) {
      const std::size_t p = pc.offset + i;
      for (int c = 0; c < col.components; ++c) {
        const double v = float_at(col, p * col.components + c);
        std::string problem;
        if (!std::isfinite(v))
          problem = "expected finite values";
        else if (f.name == "Masses" && v <= 0)
          problem = "expected a mass > 0";
        else if (f.name == "InternalEnergy" && v < 0)
          problem = entropy_ics ? "expected an entropy >= 0" : "expected an internal energy >= 0";
        else if (f.name == "SmoothingLength" && v < 0)
          problem = "expected a length >= 0";
        if (problem.empty()) continue;
        throw InputError(where(format, file, pc.type, f.name) + " row " +
                         std::to_string(pc.row0 + i) + " (ParticleID " +
                         std::to_string(store.id[p]) + ") holds " + fmt(v) + "; " + problem);
      }
    }
  }
}

// HDF5: read the registry fields of one piece that its PartType group holds; returns their names.
std::set<std::string> read_hdf5_piece(const detail::IcLayout& layout, const Piece& pc,
                                      particles::ParticleStore& store) {
  const std::string& file = layout.files[pc.file];
  const std::string group_name = "PartType" + std::to_string(pc.type);
  std::set<std::string> read;
  try {
    h5::H5Handle fh = h5::open_file(file, false);
    if (!h5::has_object(fh.get(), group_name))
      throw InputError("IC file " + quoted(file) + ": group " + group_name +
                       " is missing although Header/NumPart_ThisFile[" + std::to_string(pc.type) +
                       "] = " + std::to_string(pc.file_rows));
    h5::H5Handle group = h5::open_group(fh.get(), group_name);
    for (const FieldInfo& f : particles::field_registry()) {
      if (!f.in_ics || (f.gas_only && pc.type != 0)) continue;
      if (read_field(group.get(), file, pc, f, store)) read.insert(f.name);
    }
  } catch (const h5::H5Error& e) {
    throw InputError("IC file " + quoted(file) + ", " + group_name + ": " + e.what());
  }
  return read;
}

// Reads the fields of one piece into the store; returns the registry names it filled.
using PieceReader = std::function<std::set<std::string>(const Piece&)>;

// Read this rank's pieces; returns the names of optional gas fields absent from some piece.
std::set<std::string> read_pieces(const detail::IcLayout& layout, int format,
                                  const std::vector<Piece>& pieces, const PieceReader& read_piece,
                                  particles::ParticleStore& store) {
  std::set<std::string> missing;
  for (const Piece& pc : pieces) {
    const std::string& file = layout.files[pc.file];
    const std::set<std::string> read = read_piece(pc);
    for (const FieldInfo& f : particles::field_registry()) {
      if (!f.in_ics || (f.gas_only && pc.type != 0) || read.count(f.name)) continue;
      const double table_mass = layout.header.mass_table[pc.type];
      if (f.name == "Masses") {
        // GADGET convention: a type with one mass has it in MassTable and no Masses dataset.
        if (!(table_mass > 0))
          throw InputError(where(format, file, pc.type, "Masses") +
                           " is missing and Header/MassTable[" + std::to_string(pc.type) + "] = " +
                           fmt(table_mass) + "; expected one of them to give the masses (> 0)");
        std::fill(store.mass.begin() + pc.offset, store.mass.begin() + pc.offset + pc.n,
                  table_mass);
      } else if (f.required_in_ics) {
        throw InputError(where(format, file, pc.type, f.name) + " is missing (required dataset)");
      } else {
        missing.insert(f.name);
      }
    }
    check_piece(format, file, pc, read, store, layout.header.entropy_ics);
  }
  return missing;
}

// Global duplicate detection: IDs are sent to rank hash(id) % P, sorted there, and runs of equal
// IDs reported. Memory and work per rank stay proportional to the local particle count.
struct IdRecord {
  std::uint64_t id;
  std::uint32_t file;
  std::uint32_t type;
  std::uint64_t row;
};

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser: spreads consecutive IDs evenly
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::optional<std::string> find_duplicates(const mpi::Communicator& comm,
                                           const detail::IcLayout& layout,
                                           const std::vector<Piece>& pieces,
                                           const particles::ParticleStore& store) {
  const int p = comm.size();
  std::vector<std::size_t> counts(p, 0);
  std::vector<int> dest(store.size());
  for (std::size_t i = 0; i < store.size(); ++i) {
    dest[i] = static_cast<int>(mix(store.id[i]) % static_cast<std::uint64_t>(p));
    ++counts[dest[i]];
  }
  std::vector<std::size_t> start(p, 0);
  for (int r = 1; r < p; ++r) start[r] = start[r - 1] + counts[r - 1];
  std::vector<IdRecord> send(store.size());
  for (const Piece& pc : pieces)
    for (std::uint64_t i = 0; i < pc.n; ++i) {
      const std::size_t k = pc.offset + i;
      send[start[dest[k]]++] = IdRecord{store.id[k], static_cast<std::uint32_t>(pc.file),
                                        static_cast<std::uint32_t>(pc.type), pc.row0 + i};
    }
  std::vector<std::size_t> recv_counts;
  std::vector<IdRecord> recv = comm.alltoallv(send, counts, recv_counts);
  std::sort(recv.begin(), recv.end(), [](const IdRecord& a, const IdRecord& b) {
    if (a.id != b.id) return a.id < b.id;
    if (a.file != b.file) return a.file < b.file;
    if (a.type != b.type) return a.type < b.type;
    return a.row < b.row;
  });
  // Report the smallest duplicated ID over all ranks, so the message does not depend on P.
  std::size_t run_begin = recv.size(), run_end = recv.size();
  for (std::size_t i = 0; i + 1 < recv.size(); ++i)
    if (recv[i].id == recv[i + 1].id) {
      run_begin = i;
      run_end = i + 1;
      while (run_end < recv.size() && recv[run_end].id == recv[i].id) ++run_end;
      break;
    }
  const std::uint64_t none = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t mine = run_begin < recv.size() ? recv[run_begin].id : none;
  const std::uint64_t smallest = comm.min<unsigned long long>(mine);
  // The flag separates "no duplicate" from a duplicated ID that happens to equal the sentinel.
  const bool any = comm.any(run_begin < recv.size());
  std::optional<std::string> error;
  if (any && mine == smallest && run_begin < recv.size()) {
    std::ostringstream os;
    os << "IC files: duplicate ParticleIDs: ID " << mine << " occurs " << (run_end - run_begin)
       << " times (";
    const std::size_t shown = std::min<std::size_t>(run_end - run_begin, 4);
    for (std::size_t k = 0; k < shown; ++k) {
      const IdRecord& rec = recv[run_begin + k];
      os << (k ? ", " : "") << "PartType" << rec.type << " row " << rec.row << " of "
         << quoted(layout.files[rec.file]);
    }
    if (run_end - run_begin > shown) os << ", ...";
    os << "); expected IDs unique across all types and files";
    error = os.str();
  }
  return comm.agree_on_error(error);
}

// Wrap coordinates into [lo, lo + L) on periodic axes; returns the number of particles moved.
std::uint64_t wrap_into_box(const Box& box, int dim, particles::ParticleStore& store) {
  std::uint64_t wrapped = 0;
  for (auto& x : store.pos) {
    bool moved = false;
    for (int d = 0; d < dim && d < 3; ++d) {
      if (!box.periodic[d] || !(box.len[d] > 0)) continue;
      const double l = box.len[d];
      double rel = x[d] - box.lo[d];
      if (rel >= 0 && rel < l) continue;
      rel -= l * std::floor(rel / l);
      if (rel >= l || rel < 0) rel = 0;  // -tiny + L rounds to L
      x[d] = box.lo[d] + rel;
      moved = true;
    }
    if (moved) ++wrapped;
  }
  return wrapped;
}

}  // namespace

std::optional<Vec3> resolve_box_sides(const std::vector<double>& param_box, const IcHeader& ic,
                                      int dim) {
  if (param_box.size() != 0 && param_box.size() != 1 && param_box.size() != 3)
    throw InputError("BoxSize in the parameter file has " + std::to_string(param_box.size()) +
                     " values; expected 1 (cube) or 3 sides");
  for (double v : param_box)
    if (!std::isfinite(v) || v < 0)
      throw InputError("BoxSize in the parameter file holds " + fmt(v) + "; expected sides >= 0");
  std::optional<Vec3> param;
  if (param_box.size() == 1 && param_box[0] > 0)
    param = Vec3{param_box[0], param_box[0], param_box[0]};
  if (param_box.size() == 3 && (param_box[0] > 0 || param_box[1] > 0 || param_box[2] > 0))
    param = Vec3{param_box[0], param_box[1], param_box[2]};
  const int nd = std::clamp(dim, 1, 3);
  // BoxSize 0 asks for open boundaries, as 0 in the IC header does; ICs that say periodic
  // disagree with it.
  const bool param_open = !param_box.empty() && !param;
  if (param_open && ic.box_sides)
    throw InputError(
        "BoxSize disagreement: the parameter file gives BoxSize = 0 (open "
        "boundaries) but " +
        ic.box_source + " = " + fmt((*ic.box_sides)[0]) +
        " (periodic); correct one of them or remove BoxSize from the parameter "
        "file");
  std::optional<Vec3> result = param ? param : (param_open ? std::nullopt : ic.box_sides);
  if (param && ic.box_sides) {
    auto differ = [](double a, double b) {
      return std::abs(a - b) > kBoxTolerance * std::max(std::abs(a), std::abs(b));
    };
    bool mismatch = false;
    const Vec3& p = *param;
    const Vec3& f = *ic.box_sides;
    double pmax = 0;
    for (int d = 0; d < nd; ++d) pmax = std::max(pmax, p[d]);
    bool p_cubic = true;
    for (int d = 1; d < nd; ++d) p_cubic = p_cubic && p[d] == p[0];
    if (ic.box_is_scalar && !p_cubic) {
      mismatch = differ(f[0], pmax);  // GADGET's scalar BoxSize is the largest side
    } else {
      for (int d = 0; d < nd; ++d) mismatch = mismatch || differ(p[d], f[d]);
    }
    if (mismatch) {
      auto text = [](const Vec3& v, bool scalar) {
        if (scalar) return fmt(v[0]);
        std::string s = "[";
        for (int d = 0; d < 3; ++d) s += (d ? ", " : "") + fmt(v[d]);
        return s + "]";
      };
      throw InputError("BoxSize disagreement: the parameter file gives BoxSize = " +
                       text(p, param_box.size() == 1) + " but " + ic.box_source + " = " +
                       text(f, ic.box_is_scalar) + " (they must agree to a relative " +
                       fmt(kBoxTolerance) +
                       "); correct one of them or remove BoxSize from the "
                       "parameter file");
    }
  }
  if (result)
    for (int d = nd; d < 3; ++d) (*result)[d] = 0;
  return result;
}

IcData read_initial_conditions(const mpi::Communicator& comm, const std::string& init_cond_file,
                               const IcReadOptions& opts, particles::ParticleStore& out) {
  // Identical options on every rank: the same verdict without a collective.
  if (opts.format < 1 || opts.format > 3)
    throw InputError("ICFormat = " + std::to_string(opts.format) +
                     "; expected 1 or 2 (GADGET binary) or 3 (HDF5)");
  const bool binary = opts.format != 3;
  h5::silence_hdf5_errors();
  // ---- phase A: rank 0 finds the files and reads every header --------------------------------
  std::optional<std::string> error;
  std::string blob;
  if (comm.is_root()) {
    try {
      blob = binary ? detail::serialize(detail::read_binary_ic_set(init_cond_file, opts.format))
                    : detail::serialize(detail::read_ic_layout(init_cond_file, opts.dim));
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (auto agreed = comm.agree_on_error(error)) throw InputError(*agreed);
  comm.broadcast(blob);
  detail::BinaryIcSet binary_set;
  if (binary) binary_set = detail::deserialize_binary(blob);
  const detail::IcLayout layout = binary ? binary_set.layout : detail::deserialize(blob);

  IcData data;
  data.header = layout.header;
  data.header.format = opts.format;
  data.files = layout.files;
  // Identical inputs on every rank, so every rank reaches the same verdict without a collective.
  std::optional<Vec3> sides = resolve_box_sides(opts.box_size, layout.header, opts.dim);
  if (sides) {
    data.box = opts.periodic ? Box::periodic_box(*sides, opts.dim) : Box{};
    if (!opts.periodic) data.box.len = *sides;
  }
  if (layout.header.ignored_type6 > 0)
    log::warning("IC file " + quoted(layout.files[0]) + ": ignoring " +
                 std::to_string(layout.header.ignored_type6) +
                 " particles of type 6 (SWIFT neutrinos); gadfly knows types 0-5");

  // ---- phase B: every rank reads its balanced share of each type -----------------------------
  std::vector<Piece> pieces;
  std::size_t n_local = 0, n_gas = 0;
  for (int t = 0; t < kNumTypes; ++t) {
    const std::uint64_t total = layout.header.num_total[t];
    const std::uint64_t lo = share_begin(total, comm.rank(), comm.size());
    const std::uint64_t hi = share_begin(total, comm.rank() + 1, comm.size());
    std::uint64_t file_begin = 0;
    for (std::size_t k = 0; k < layout.files.size(); ++k) {
      const std::uint64_t rows = layout.per_file[k][t];
      const std::uint64_t a = std::max(lo, file_begin), b = std::min(hi, file_begin + rows);
      if (a < b)
        pieces.push_back(
            Piece{static_cast<int>(k), t, a - file_begin, b - a, rows, n_local + (a - lo)});
      file_begin += rows;
    }
    if (t == 0) n_gas = hi - lo;
    n_local += hi - lo;
  }
  // The optional gas columns are the caller's choice.
  const bool with_velocity_gradient = out.with_velocity_gradient;
  const bool with_rho_sync = out.with_rho_sync;
  const bool with_pm = out.with_pm;
  out = particles::ParticleStore{};
  out.with_velocity_gradient = with_velocity_gradient;
  out.with_rho_sync = with_rho_sync;
  out.with_pm = with_pm;
  out.resize(n_local, n_gas);
  for (const Piece& pc : pieces)
    std::fill(out.type.begin() + pc.offset, out.type.begin() + pc.offset + pc.n,
              static_cast<std::int8_t>(pc.type));
  std::set<std::string> missing;
  PieceReader read_piece = [&](const Piece& pc) { return read_hdf5_piece(layout, pc, out); };
  if (binary)
    read_piece = [&](const Piece& pc) {
      return detail::read_binary_rows(binary_set, pc.file, pc.type, pc.row0, pc.n, pc.offset, out);
    };
  try {
    missing = read_pieces(layout, opts.format, pieces, read_piece, out);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (auto agreed = comm.agree_on_error(error)) throw InputError(*agreed);
  data.has_smoothing_length = layout.header.num_total[0] > 0 &&
                              comm.min<int>(missing.count("SmoothingLength") ? 0 : 1) == 1;

  // ---- phase C: IDs unique over all ranks and files ----------------------------------------
  if (auto agreed = find_duplicates(comm, layout, pieces, out)) throw InputError(*agreed);

  // ---- phase D: periodic wrap ---------------------------------------------------------------
  data.wrapped_count = comm.sum<unsigned long long>(wrap_into_box(data.box, opts.dim, out));
  return data;
}

}  // namespace gadfly::io
