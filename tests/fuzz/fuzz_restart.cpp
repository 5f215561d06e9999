// libFuzzer target: the restart-file reader. The bytes edit a valid restart file (written once
// per process from a store with every column set and a run record; h5_editor.hpp). Any input
// ends in a store and a record or in InputError naming the file; nothing else (no crash, no
// other exception, no unbounded allocation).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "fuzz_common.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/restart_file.hpp"
#include "gadfly/particles/particle_store.hpp"
#include "h5_editor.hpp"

namespace {

gadfly::particles::ParticleStore with_all_columns() {
  gadfly::particles::ParticleStore p;
  p.with_pm = p.with_rho_sync = p.with_velocity_gradient = true;
  return p;
}

// A valid file: 6 particles, 4 of them gas, every byte of every column set; a small record.
const std::string& base_file() {
  static const std::string path = [] {
    const std::string b = gadfly::fuzz::input_path("restart_base") + ".hdf5";
    gadfly::particles::ParticleStore p = with_all_columns();
    p.resize(6, 4);
    int k = 0;
    auto fill = [&](const char*, auto& c) {
      auto* bytes = reinterpret_cast<unsigned char*>(c.data());
      for (std::size_t j = 0; j < c.size() * sizeof(c[0]); ++j) bytes[j] = (j + k) % 0x40;
      ++k;
    };
    p.for_each_column(fill);
    p.for_each_gas_column(fill);
    gadfly::io::RunRecord run;
    run.reals["Box"] = {0, 0, 0, 1, 1, 1};
    run.integers["Step"] = {12};
    run.texts["UsedParameters"] = "TimeMax 1\n";
    gadfly::io::write_restart_file(b, p, gadfly::io::RestartOrigin{}, run);
    return b;
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)gadfly::fuzz::comm();
  const std::string path = gadfly::fuzz::input_path("restart") + ".hdf5";
  std::filesystem::copy_file(base_file(), path, std::filesystem::copy_options::overwrite_existing);
  gadfly::fuzz::edit_hdf5(path, data, size);
  gadfly::particles::ParticleStore store = with_all_columns();
  gadfly::io::RunRecord run;
  try {
    gadfly::io::read_restart_file(path, store, &run);
  } catch (const gadfly::InputError& e) {
    if (std::string(e.what()).find(path) == std::string::npos) __builtin_trap();
  }
  std::remove(path.c_str());
  return 0;
}
