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
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<char> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void run_one(const std::filesystem::path& path) {
  const std::vector<char> bytes = read_file(path);
  // a copy of exactly the input's size, so that ASan sees a read past its end
  std::vector<std::uint8_t> input(bytes.begin(), bytes.end());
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
