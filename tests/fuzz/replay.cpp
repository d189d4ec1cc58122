// Runs a fuzz target's entry point over the regression corpus without libFuzzer, so
// that every crash ever found stays a test of the normal build. Arguments are corpus
// folders (every regular file in them, in name order) or single files. A missing path,
// an unreadable file, or no input at all (an empty or missing corpus folder) fails:
// a replay that replays nothing must not pass.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (int k = 1; k < argc; ++k) {
    std::error_code ec;
    const fs::path path(argv[k]);
    if (fs::is_directory(path, ec)) {
      std::vector<std::string> in_dir;
      for (const auto& e : fs::directory_iterator(path, ec))
        if (e.is_regular_file()) in_dir.push_back(e.path().string());
      if (ec) { std::fprintf(stderr, "%s: cannot list: %s\n", argv[k], ec.message().c_str()); return 1; }
      if (in_dir.empty()) { std::fprintf(stderr, "%s: no inputs in this corpus folder\n", argv[k]); return 1; }
      std::sort(in_dir.begin(), in_dir.end());
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else if (fs::is_regular_file(path, ec)) {
      files.push_back(path.string());
    } else {
      std::fprintf(stderr, "%s: no such corpus file or folder\n", argv[k]);
      return 1;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "no inputs: give corpus folders or files\n");
    return 1;
  }
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  int n = 0;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) { std::fprintf(stderr, "%s: cannot open\n", f.c_str()); return 1; }
    const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
    ++n;
  }
  std::printf("%d inputs replayed without a crash\n", n);
  return 0;
}
