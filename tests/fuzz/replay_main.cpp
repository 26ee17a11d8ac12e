// Without libFuzzer (the g++ build, CI): runs a fuzz target over its checked-in corpus, then over
// N deterministic mutations of it (byte flips, truncations, insertions, splices; seed fixed), so
// every CI run both replays every input libFuzzer ever kept and fuzzes a little.
// usage: <target> CORPUS_DIR [MUTATIONS]; exit 0 when every input ran (a crash aborts).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " CORPUS_DIR [MUTATIONS]\n";
    return 2;
  }
  const long mutations = argc > 2 ? std::atol(argv[2]) : 20000;
  std::vector<std::vector<uint8_t>> corpus;
  for (const auto& e : std::filesystem::directory_iterator(argv[1])) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    corpus.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  if (corpus.empty()) corpus.push_back({});
  for (const auto& c : corpus) LLVMFuzzerTestOneInput(c.data(), c.size());
  std::mt19937_64 rng(20261216);
  auto pick = [&](size_t n) { return n == 0 ? 0 : static_cast<size_t>(rng() % n); };
  for (long i = 0; i < mutations; ++i) {
    auto x = corpus[pick(corpus.size())];
    const int edits = 1 + static_cast<int>(pick(4));
    for (int k = 0; k < edits; ++k) {
      switch (pick(5)) {
        case 0:  // flip a byte
          if (!x.empty()) x[pick(x.size())] ^= static_cast<uint8_t>(1 + pick(255));
          break;
        case 1:  // truncate
          x.resize(pick(x.size() + 1));
          break;
        case 2:  // insert random bytes
          x.insert(x.begin() + static_cast<long>(pick(x.size() + 1)), 1 + pick(8), static_cast<uint8_t>(rng()));
          break;
        case 3: {  // splice another input's tail
          const auto& y = corpus[pick(corpus.size())];
          const size_t at = pick(x.size() + 1), from = pick(y.size() + 1);
          x.resize(at);
          x.insert(x.end(), y.begin() + static_cast<long>(from), y.end());
          break;
        }
        default:  // an extreme value in a 4-byte field
          if (x.size() >= 4) {
            const uint32_t v = pick(2) ? 0xffffffffu : 0x7fffffffu;
            std::memcpy(x.data() + pick(x.size() - 3), &v, 4);
          }
      }
    }
    LLVMFuzzerTestOneInput(x.data(), x.size());
  }
  std::cout << argv[0] << ": " << corpus.size() << " corpus inputs and " << mutations << " mutations ran\n";
  return 0;
}
