// IC file discovery and header parsing (formats.md 1.1, 1.3 and 1.9 "Reading ICs").
#include "ic_layout.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "byte_text.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/hdf5_helpers.hpp"

namespace gadfly::io::detail {
namespace {

constexpr int kSwiftNumTypes = 7;  // SWIFT adds type 6 (neutrinos)

// Per-file header values before merging.
struct FileHeader {
  std::array<std::uint64_t, kNumTypes> this_file{};
  std::uint64_t type6_this = 0;
  std::optional<std::array<std::uint64_t, kNumTypes>> total;  // NumPart_Total (+ high word)
  std::uint64_t type6_total = 0;
  bool seven_types = false;
};

[[noreturn]] void bad(const std::string& file, const std::string& what) {
  throw InputError("IC file " + quoted(file) + ": " + what);
}

// Read a per-type header array (length 6 GADGET or 7 SWIFT) as non-negative integers.
std::optional<std::vector<std::uint64_t>> read_type_counts(hid_t header, const std::string& file,
                                                           const std::string& name) {
  if (!h5::has_attribute(header, name)) return std::nullopt;
  h5::ObjectShape s = h5::attribute_shape(header, name);
  if (s.type_class != H5T_INTEGER)
    bad(file, "Header/" + name + " is not an integer array; expected uint32 or uint64 [6]");
  if (s.elements() != kNumTypes && s.elements() != kSwiftNumTypes)
    bad(file, "Header/" + name + " has " + std::to_string(s.elements()) +
                  " elements; expected 6 (GADGET) or 7 (SWIFT)");
  std::vector<long long> v = h5::read_attribute_int64(header, name);
  std::vector<std::uint64_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    // A negative value read through a signed type is a corrupt header, not a huge count.
    if (v[i] < 0 && s.is_signed)
      bad(file, "Header/" + name + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) +
                    "; expected a count >= 0");
    out[i] = static_cast<std::uint64_t>(v[i]);
  }
  return out;
}

double read_first_double(hid_t loc, const std::string& file, const std::string& name,
                         double fallback) {
  if (!h5::has_attribute(loc, name)) return fallback;
  std::vector<double> v = h5::read_attribute_doubles(loc, name);
  if (v.empty()) bad(file, "Header/" + name + " is empty");
  return v[0];
}

h5::H5Handle open_ic_file(const std::string& path) {
  if (!file_exists(path)) throw InputError("IC file " + quoted(path) + " not found");
  if (!h5::is_hdf5_file(path))
    bad(path,
        "not an HDF5 file (no HDF5 signature found); expected GADGET format 3 or SWIFT "
        "HDF5 initial conditions");
  try {
    return h5::open_file(path, false);
  } catch (const h5::H5Error& e) {
    bad(path, std::string("cannot be opened: truncated or corrupt HDF5 file [") + e.what() + "]");
  }
}

// Parse Header of one file; fills the merged header from file 0 only.
FileHeader parse_file_impl(const std::string& path, int k, int dim, IcHeader& merged) {
  h5::H5Handle file = open_ic_file(path);
  if (!h5::has_object(file.get(), "Header"))
    bad(path,
        "no Header group; expected /Header with NumPart_ThisFile, NumPart_Total, "
        "MassTable, BoxSize, ...");
  h5::H5Handle header = h5::open_group(file.get(), "Header");
  const hid_t h = header.get();
  FileHeader fh;
  std::string found_total_name = "NumPart_Total";

  auto total = read_type_counts(h, path, "NumPart_Total");
  auto high = read_type_counts(h, path, "NumPart_Total_HighWord");
  if (!high) high = read_type_counts(h, path, "NumPart_Total_HW");  // GADGET-2.0.7 spelling
  if (total) {
    if (high && high->size() != total->size())
      bad(path, "Header/NumPart_Total has " + std::to_string(total->size()) +
                    " elements but NumPart_Total_HighWord has " + std::to_string(high->size()));
    std::array<std::uint64_t, kNumTypes> t{};
    for (std::size_t i = 0; i < total->size(); ++i) {
      std::uint64_t v = (*total)[i] + (high ? ((*high)[i] << 32) : 0);
      if (i < static_cast<std::size_t>(kNumTypes))
        t[i] = v;
      else
        fh.type6_total = v;
    }
    fh.total = t;
    fh.seven_types = total->size() == static_cast<std::size_t>(kSwiftNumTypes);
  }
  auto this_file = read_type_counts(h, path, "NumPart_ThisFile");
  if (!this_file) {
    // SWIFT's single-file ICs need only NumPart_Total; there "this file" is "all".
    if (!total) bad(path, "Header has neither NumPart_ThisFile nor NumPart_Total");
    this_file = total;
  }
  for (std::size_t i = 0; i < this_file->size(); ++i) {
    std::uint64_t v = (*this_file)[i];
    if (i < static_cast<std::size_t>(kNumTypes))
      fh.this_file[i] = v;
    else
      fh.type6_this = v;
  }
  fh.seven_types = fh.seven_types || this_file->size() == static_cast<std::size_t>(kSwiftNumTypes);

  if (k > 0) return fh;

  // ---- file 0 carries the values that describe the whole set ----
  merged.flavour = "GADGET";
  if (fh.seven_types) merged.flavour = "SWIFT";
  if (h5::has_attribute(h, "Code")) {
    h5::ObjectShape s = h5::attribute_shape(h, "Code");
    if (s.type_class == H5T_STRING && h5::read_attribute_string(h, "Code") == "SWIFT")
      merged.flavour = "SWIFT";
  }
  if (h5::has_attribute(h, "MassTable")) {
    std::vector<double> m = h5::read_attribute_doubles(h, "MassTable");
    if (m.size() != static_cast<std::size_t>(kNumTypes) &&
        m.size() != static_cast<std::size_t>(kSwiftNumTypes))
      bad(path, "Header/MassTable has " + std::to_string(m.size()) +
                    " elements; expected 6 (GADGET) or 7 (SWIFT)");
    for (int i = 0; i < kNumTypes; ++i) merged.mass_table[i] = m[i];
  }
  merged.time = read_first_double(h, path, "Time", 0.0);
  merged.redshift = read_first_double(h, path, "Redshift", 0.0);
  merged.num_files = 1;
  if (h5::has_attribute(h, "NumFilesPerSnapshot")) {
    std::vector<long long> n = h5::read_attribute_int64(h, "NumFilesPerSnapshot");
    if (n.empty() || n[0] < 1)
      bad(path, "Header/NumFilesPerSnapshot = " +
                    (n.empty() ? std::string("[]") : std::to_string(n[0])) + "; expected >= 1");
    merged.num_files = static_cast<int>(n[0]);
  }
  if (h5::has_attribute(h, "Flag_Entropy_ICs")) {
    std::vector<long long> f = h5::read_attribute_int64(h, "Flag_Entropy_ICs");
    merged.entropy_ics = !f.empty() && f[0] != 0;
  }
  if (h5::has_attribute(h, "Dimension")) {
    std::vector<long long> d = h5::read_attribute_int64(h, "Dimension");
    if (!d.empty() && d[0] != dim)
      bad(path, "Header/Dimension = " + std::to_string(d[0]) + " but this build is " +
                    std::to_string(dim) + "-dimensional (GADFLY_DIM)");
  }
  // Box: three sides in /Parameters (BoxSizeSides in gadfly snapshots, BoxSize[3] in ICs made
  // by ics/) win over the scalar Header/BoxSize, which for a non-cubic box is the largest side.
  if (h5::has_object(file.get(), "Parameters")) {
    h5::H5Handle params = h5::open_group(file.get(), "Parameters");
    for (const char* name : {"BoxSize", "BoxSizeSides"}) {
      if (!h5::has_attribute(params.get(), name)) continue;
      h5::ObjectShape s = h5::attribute_shape(params.get(), name);
      if (s.type_class != H5T_FLOAT && s.type_class != H5T_INTEGER) continue;
      std::vector<double> b = h5::read_attribute_doubles(params.get(), name);
      if (b.size() == 3 && (b[0] > 0 || b[1] > 0 || b[2] > 0)) {
        merged.box_sides = Vec3{b[0], b[1], b[2]};
        merged.box_source = quoted(path) + " /Parameters/" + name;
      }
    }
  }
  if (!merged.box_sides && h5::has_attribute(h, "BoxSize")) {
    std::vector<double> b = h5::read_attribute_doubles(h, "BoxSize");
    merged.box_source = quoted(path) + " Header/BoxSize";
    if (b.size() == 1) {
      if (b[0] > 0) merged.box_sides = Vec3{b[0], b[0], b[0]};
      merged.box_is_scalar = true;
    } else if (b.size() == 3) {
      if (b[0] > 0 || b[1] > 0 || b[2] > 0) merged.box_sides = Vec3{b[0], b[1], b[2]};
    } else {
      bad(path, "Header/BoxSize has " + std::to_string(b.size()) +
                    " elements; expected a scalar or 3 sides");
    }
    if (merged.box_sides)
      for (double v : *merged.box_sides)
        if (!(v >= 0) || !std::isfinite(v))
          bad(path, "Header/BoxSize holds " + std::to_string(v) + "; expected finite sides >= 0");
  }
  return fh;
}

FileHeader parse_file(const std::string& path, int k, int dim, IcHeader& merged) {
  try {
    return parse_file_impl(path, k, dim, merged);
  } catch (const h5::H5Error& e) {
    bad(path, e.what());
  }
}

std::string type_label(int t) {
  return "[" + std::to_string(t) + "]";
}

}  // namespace

IcLayout read_ic_layout(const std::string& init_cond_file, int dim) {
  h5::silence_hdf5_errors();
  // GADGET appends ".hdf5" to InitCondFile and tries "<base>.0.hdf5" for multi-file sets; accept
  // the name with the suffix too, and a file named exactly as given.
  std::vector<std::string> candidates;
  if (ends_with(init_cond_file, ".hdf5")) {
    const std::string base = init_cond_file.substr(0, init_cond_file.size() - 5);
    candidates = {init_cond_file, base + ".0.hdf5"};
  } else {
    candidates = {init_cond_file + ".hdf5", init_cond_file + ".0.hdf5", init_cond_file};
  }
  std::string first;
  for (const auto& c : candidates)
    if (file_exists(c)) {
      first = c;
      break;
    }
  if (first.empty()) {
    std::string tried;
    for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + quoted(c);
    throw InputError("IC file not found: InitCondFile = " + quoted(init_cond_file) + "; tried " +
                     tried);
  }

  IcLayout layout;
  IcHeader& hdr = layout.header;
  std::vector<FileHeader> fhs;
  fhs.push_back(parse_file(first, 0, dim, hdr));
  layout.files.push_back(first);
  if (hdr.num_files > 1) {
    if (!ends_with(first, ".0.hdf5"))
      bad(first, "Header/NumFilesPerSnapshot = " + std::to_string(hdr.num_files) +
                     " but a multi-file set must be named <base>.0.hdf5 ... <base>." +
                     std::to_string(hdr.num_files - 1) + ".hdf5");
    const std::string base = first.substr(0, first.size() - 7);
    for (int k = 1; k < hdr.num_files; ++k) {
      std::string path = base + "." + std::to_string(k) + ".hdf5";
      if (!file_exists(path))
        throw InputError("IC file " + quoted(path) + " not found: " + quoted(first) +
                         " says NumFilesPerSnapshot = " + std::to_string(hdr.num_files));
      fhs.push_back(parse_file(path, k, dim, hdr));
      layout.files.push_back(path);
    }
  }

  // Totals: from file 0's header if present, checked against every other file and the sum.
  std::array<std::uint64_t, kNumTypes> sum{};
  std::uint64_t sum6 = 0;
  for (const auto& fh : fhs) {
    for (int t = 0; t < kNumTypes; ++t) sum[t] += fh.this_file[t];
    sum6 += fh.type6_this;
    layout.per_file.push_back(fh.this_file);
  }
  hdr.num_total = fhs[0].total ? *fhs[0].total : sum;
  for (std::size_t k = 1; k < fhs.size(); ++k)
    if (fhs[k].total && *fhs[k].total != hdr.num_total)
      for (int t = 0; t < kNumTypes; ++t)
        if ((*fhs[k].total)[t] != hdr.num_total[t])
          bad(layout.files[k], "Header/NumPart_Total" + type_label(t) + " = " +
                                   std::to_string((*fhs[k].total)[t]) + " disagrees with " +
                                   std::to_string(hdr.num_total[t]) + " in " +
                                   quoted(layout.files[0]));
  for (int t = 0; t < kNumTypes; ++t)
    if (sum[t] != hdr.num_total[t]) {
      std::ostringstream os;
      os << "Header/NumPart_Total" << type_label(t) << " = " << hdr.num_total[t]
         << " but the sum of NumPart_ThisFile" << type_label(t) << " over " << fhs.size()
         << " file(s) is " << sum[t];
      bad(layout.files[0], os.str());
    }
  hdr.ignored_type6 = fhs[0].total ? fhs[0].type6_total : sum6;
  std::uint64_t all = 0;
  for (auto n : hdr.num_total) all += n;
  if (all == 0)
    bad(layout.files[0],
        "holds no particles (NumPart_Total is zero for types 0-5); expected at "
        "least one particle");
  return layout;
}

// ---- broadcast serialisation: plain bytes in a std::string --------------------------------

std::string serialize(const IcLayout& layout) {
  std::string s;
  const IcHeader& h = layout.header;
  put(s, h.num_total);
  put(s, h.mass_table);
  put(s, h.time);
  put(s, h.redshift);
  put<char>(s, h.box_sides ? 1 : 0);
  put(s, h.box_sides ? *h.box_sides : Vec3{});
  put_string(s, h.box_source);
  put<char>(s, h.box_is_scalar ? 1 : 0);
  put(s, h.num_files);
  put<char>(s, h.entropy_ics ? 1 : 0);
  put_string(s, h.flavour);
  put(s, h.ignored_type6);
  put<std::uint64_t>(s, layout.files.size());
  for (std::size_t k = 0; k < layout.files.size(); ++k) {
    put_string(s, layout.files[k]);
    put(s, layout.per_file[k]);
  }
  return s;
}

IcLayout deserialize(const std::string& bytes) {
  IcLayout layout;
  IcHeader& h = layout.header;
  ByteReader r{bytes};
  h.num_total = r.get<std::array<std::uint64_t, kNumTypes>>();
  h.mass_table = r.get<std::array<double, kNumTypes>>();
  h.time = r.get<double>();
  h.redshift = r.get<double>();
  const bool has_box = r.get<char>() != 0;
  const Vec3 box = r.get<Vec3>();
  if (has_box) h.box_sides = box;
  h.box_source = r.get_string();
  h.box_is_scalar = r.get<char>() != 0;
  h.num_files = r.get<int>();
  h.entropy_ics = r.get<char>() != 0;
  h.flavour = r.get_string();
  h.ignored_type6 = r.get<std::uint64_t>();
  const auto n = static_cast<std::size_t>(r.get<std::uint64_t>());
  for (std::size_t k = 0; k < n; ++k) {
    layout.files.push_back(r.get_string());
    layout.per_file.push_back(r.get<std::array<std::uint64_t, kNumTypes>>());
  }
  return layout;
}

}  // namespace gadfly::io::detail
