// The fuzz targets' inputs as a regression test: outside the fuzz preset each target is linked
// with this main() instead of libFuzzer's, and ctest runs it over the committed corpus (every
// file of the directories and files given), so each build -- the release build and the
// sanitize build's ASan + UBSan -- replays every input the campaigns kept, the crash
// reproducers among them. A target signals a broken invariant by aborting; an input that
// makes the parser crash, leak or trip a sanitizer fails the test the same way.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

// the input with exactly its size, so that ASan sees a read past its end
std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "error: %s: cannot open\n", path.c_str());
    std::exit(2);
  }
  std::vector<std::uint8_t> bytes;
  std::transform(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(),
                 std::back_inserter(bytes), [](char c) { return static_cast<std::uint8_t>(c); });
  if (in.bad()) {
    std::fprintf(stderr, "error: %s: read failed\n", path.c_str());
    std::exit(2);
  }
  return bytes;
}

void run_one(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> input = read_file(path);
  (void)LLVMFuzzerTestOneInput(input.empty() ? nullptr : input.data(), input.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  std::size_t count = 0;
  for (int a = 1; a < argc; ++a) {
    const std::filesystem::path root(argv[a]);
    std::error_code ec;
    if (std::filesystem::is_directory(root, ec)) {
      std::vector<std::filesystem::path> files;
      for (const auto& entry : std::filesystem::directory_iterator(root)) {
        if (entry.is_regular_file()) {
          files.push_back(entry.path());
        }
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        run_one(f);
        ++count;
      }
    } else if (std::filesystem::is_regular_file(root, ec)) {
      run_one(root);
      ++count;
    } else {
      std::fprintf(stderr, "error: %s: no such corpus file or directory\n", argv[a]);
      return 2;
    }
  }
  if (count == 0) {
    std::fprintf(stderr, "error: no input in the corpus given\n");
    return 2;
  }
  std::printf("%zu inputs replayed, no crash\n", count);
  return 0;
}
