// libFuzzer target: the checkpoint reader, down to the solver state. The first byte
// chooses the mode: even, the input is a whole file (header, checksum); odd, the rest
// is a payload that gets a valid header, so that mutations reach the record decoder
// and the consistency checks behind the checksum. Any input either loads or throws
// CheckpointError; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <Kokkos_Core.hpp>

#include "checkpoint.hpp"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  Kokkos::initialize(*argc, *argv);
  std::atexit([] { Kokkos::finalize(); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 1) bytes = app::ckpt::seal(bytes);
  try {
    const auto records = app::ckpt::decode(bytes, "fuzz.bin");
    dem::Simulation sim;
    app::RunFrame frame;
    app::get_simulation(records, sim, frame);
  } catch (const app::ckpt::CheckpointError&) {
  }
  return 0;
}
