// Raw DEFLATE (RFC 1951) for the viewer page: one block of the fixed Huffman codes, LZ77 matches found
// through hash chains over a 32 KiB window. The browser inflates it with DecompressionStream('deflate-raw').
// Not the best ratio (no dynamic codes), but three.js's text shrinks about threefold and the code stays small.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/view_page.hpp"

namespace vtmotion {
namespace {

struct BitWriter {
  std::string out;
  std::uint32_t acc = 0;
  int n = 0;
  // `count` bits of `bits`, least significant first (count <= 16).
  void put(std::uint32_t bits, int count) {
    acc |= bits << n;
    n += count;
    while (n >= 8) {
      out += static_cast<char>(acc & 0xffu);
      acc >>= 8;
      n -= 8;
    }
  }
  // A Huffman code: most significant bit first.
  void code(std::uint32_t c, int length) {
    std::uint32_t r = 0;
    for (int i = 0; i < length; ++i) r |= ((c >> i) & 1u) << (length - 1 - i);
    put(r, length);
  }
  void flush() {
    if (n > 0) out += static_cast<char>(acc & 0xffu);
    acc = 0;
    n = 0;
  }
};

void literal_length_symbol(BitWriter& w, int s) {
  if (s < 144) w.code(0x30 + s, 8);
  else if (s < 256) w.code(0x190 + (s - 144), 9);
  else if (s < 280) w.code(s - 256, 7);
  else w.code(0xc0 + (s - 280), 8);
}

constexpr std::array<int, 29> kLengthBase = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                             31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr std::array<int, 30> kDistBase = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
                                           193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::array<int, 30> kDistExtra = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

void match(BitWriter& w, int length, int distance) {
  int l = 28;
  while (kLengthBase[l] > length) --l;
  literal_length_symbol(w, 257 + l);
  if (kLengthExtra[l]) w.put(static_cast<std::uint32_t>(length - kLengthBase[l]), kLengthExtra[l]);
  int d = 29;
  while (kDistBase[d] > distance) --d;
  w.code(static_cast<std::uint32_t>(d), 5);
  if (kDistExtra[d]) w.put(static_cast<std::uint32_t>(distance - kDistBase[d]), kDistExtra[d]);
}

}  // namespace

std::string deflate_raw(std::string_view in) {
  constexpr int kWindow = 32768, kMinMatch = 3, kMaxMatch = 258, kHashBits = 15, kMaxChain = 48;
  const int n = static_cast<int>(in.size());
  const auto* s = reinterpret_cast<const unsigned char*>(in.data());
  std::vector<int> head(1u << kHashBits, -1), prev(kWindow, -1);
  auto hash = [&](int i) { return ((s[i] << 10) ^ (s[i + 1] << 5) ^ s[i + 2]) & ((1 << kHashBits) - 1); };
  auto insert = [&](int i) {
    if (i + 2 >= n) return;
    const int h = hash(i);
    prev[i & (kWindow - 1)] = head[h];
    head[h] = i;
  };
  BitWriter w;
  w.put(1, 1);  // BFINAL
  w.put(1, 2);  // BTYPE 01: fixed Huffman codes
  int i = 0;
  while (i < n) {
    int best = 0, best_dist = 0;
    if (i + kMinMatch <= n) {
      int cand = head[hash(i)];
      const int limit = std::min(kMaxMatch, n - i);
      for (int chain = 0; cand >= 0 && i - cand <= kWindow - 1 && chain < kMaxChain; ++chain) {
        if (s[cand + best] == s[i + best]) {
          int l = 0;
          while (l < limit && s[cand + l] == s[i + l]) ++l;
          if (l > best) {
            best = l;
            best_dist = i - cand;
            if (l == limit) break;
          }
        }
        const int next = prev[cand & (kWindow - 1)];
        if (next >= cand) break;
        cand = next;
      }
    }
    if (best >= kMinMatch) {
      match(w, best, best_dist);
      for (int k = 0; k < best; ++k) insert(i + k);
      i += best;
    } else {
      literal_length_symbol(w, s[i]);
      insert(i);
      ++i;
    }
  }
  literal_length_symbol(w, 256);  // end of block
  w.flush();
  return w.out;
}

}  // namespace vtmotion
