// libFuzzer target: the initial-conditions readers. The first byte picks ICFormat: 1 or 2
// (GADGET binary), whose file is the remaining bytes, or 3 (HDF5), for which the remaining
// bytes edit a valid IC file (h5_editor.hpp; the second byte picks it from base/). Any input
// ends in particles or in InputError naming the file; nothing else (no crash, no other
// exception, no unbounded allocation: libFuzzer's -malloc_limit_mb stops one).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "fuzz_common.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/ic_reader.hpp"
#include "gadfly/particles/particle_store.hpp"
#include "h5_editor.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  (void)gadfly::fuzz::comm();
  const int format = 1 + data[0] % 3;
  const std::string base = gadfly::fuzz::input_path("ic");
  const std::string path = format == 3 ? base + ".hdf5" : base;
  if (format == 3) {
    static const char* kBases[] = {"ic_gas27.hdf5", "ic_dm27.hdf5"};
    std::filesystem::copy_file(std::string(GADFLY_FUZZ_BASE_DIR "/") + kBases[data[1] % 2], path,
                               std::filesystem::copy_options::overwrite_existing);
    gadfly::fuzz::edit_hdf5(path, data + 2, size - 2);
  } else {
    gadfly::fuzz::write_input(path, data + 1, size - 1);
  }
  gadfly::io::IcReadOptions opts;
  opts.format = format;
  gadfly::particles::ParticleStore store;
  try {
    gadfly::io::read_initial_conditions(gadfly::fuzz::comm(), base, opts, store);
  } catch (const gadfly::InputError& e) {
    if (std::string(e.what()).find(base) == std::string::npos) __builtin_trap();
  }
  std::remove(path.c_str());
  return 0;
}
