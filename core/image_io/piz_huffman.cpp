// PIZ's Huffman decoding (piz_huffman.h): the code table read and checked, a 12-bit look-up table
// of one or two symbols an entry, and a loop of four look-ups a 64-bit read; runs, codes longer
// than 12 bits and the block's last bits one symbol at a time, every read and write checked.
#include "image_io/piz_huffman.h"

#include <algorithm>
#include <cstring>
#include <vector>

namespace hdrcast {
namespace {

constexpr int kMaxCodeLength = 58;
constexpr uint32_t kSymbolRange = 65537;  // the 16-bit values and one more, for the run symbol
constexpr int kShortZeroRun = 59;         // 59 to 62: 2 to 5 unused symbols
constexpr int kLongZeroRun = 63;          // 63, then 8 bits: 6 to 261 unused symbols
constexpr int kTableBits = 12;
constexpr size_t kHeaderBytes = 20;

enum Kind : uint8_t { kLiterals = 0, kRun = 1, kLong = 2 };

// Read in the loop as one 64-bit word: its low byte is the shift (a shift's count is taken
// modulo 64, so the word itself is the count), the kind a test, the values the high half.
struct Entry {
  uint8_t bits = 0;          // bits of every code the entry gives
  uint8_t values = 0;        // 1 or 2
  uint8_t first_length = 0;  // bits of the first symbol's code
  uint8_t kind = kLong;      // kLong: a code longer than kTableBits starts here
  uint16_t first = 0, second = 0;
};
static_assert(sizeof(Entry) == 8);
constexpr uint64_t kKindBits = uint64_t(0xff) << 24;

// A block's code, rebuilt for each block by this thread.
struct Code {
  uint32_t count[kMaxCodeLength + 1];
  uint64_t first_code[kMaxCodeLength + 1];   // the numerically lowest code of each length
  uint32_t first_index[kMaxCodeLength + 1];  // where that length's symbols start in `symbols`
  int max_length = 0;
  uint32_t run_symbol = 0;
  // The lengths above kTableBits that have codes, shortest first: each one's lowest code shifted
  // to the top of 64 bits, and where its symbols start. A window at or above a length's base
  // (and below every shorter one's) begins a code of that length.
  struct Long {
    uint64_t base;
    uint32_t first_index;
    int length;
  };
  Long longs[kMaxCodeLength];
  int long_count = 0;
  std::vector<uint32_t> read;     // symbol << 6 | length, in symbol order, as the table holds them
  std::vector<uint32_t> symbols;  // by length, then symbol: the canonical order of the codes
  Entry table[1 << kTableBits];
};

uint64_t load_big_endian64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_bswap64(v);
}

uint32_t load_little_endian32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// Reads the code lengths of symbols [low, high] from `p` (up to `end`), moving `p` past the last
// byte touched, and builds the canonical code and its look-up table.
bool read_code(const uint8_t*& p, const uint8_t* end, uint32_t low, uint32_t high, Code& code,
               const char** why) {
  uint64_t bits = 0;
  int held = 0;
  auto take = [&](int n, uint32_t& v) {
    while (held < n) {
      if (p == end) return false;
      bits = bits << 8 | *p++;
      held += 8;
    }
    held -= n;
    v = uint32_t(bits >> held) & ((1u << n) - 1);
    return true;
  };
  code.read.clear();
  std::fill(std::begin(code.count), std::end(code.count), 0u);
  for (uint32_t symbol = low; symbol <= high; ++symbol) {
    uint32_t length;
    if (!take(6, length)) {
      *why = "the code table is cut short";
      return false;
    }
    if (length >= uint32_t(kShortZeroRun)) {
      uint32_t zeros = length - kShortZeroRun + 2;
      if (length == uint32_t(kLongZeroRun)) {
        if (!take(8, zeros)) {
          *why = "the code table is cut short";
          return false;
        }
        zeros += 2 + kLongZeroRun - kShortZeroRun;
      }
      if (uint64_t(symbol) + zeros > uint64_t(high) + 1) {
        *why = "a run of unused symbols past the code table's end";
        return false;
      }
      symbol += zeros - 1;
    } else if (length > 0) {
      code.read.push_back(symbol << 6 | length);
      ++code.count[length];
    }
  }
  code.run_symbol = high;
  // The canonical code, as OpenEXR assigns it: longer codes are numerically lower, and within a
  // length codes rise with the symbol. It must be complete (its lengths' Kraft sum exactly 1),
  // or codes would overlap.
  uint64_t c = 0;
  code.max_length = 0;
  for (int l = kMaxCodeLength; l > 0; --l) {
    if ((c + code.count[l]) & 1) {
      *why = "the code lengths do not make a complete prefix code";
      return false;
    }
    if (code.count[l] && !code.max_length) code.max_length = l;
    code.first_code[l] = c;
    c = (c + code.count[l]) >> 1;
  }
  if (c != 1) {
    *why = "the code lengths do not make a complete prefix code";
    return false;
  }
  uint32_t at = 0;
  for (int l = 1; l <= kMaxCodeLength; ++l) {
    code.first_index[l] = at;
    at += code.count[l];
  }
  code.long_count = 0;
  for (int l = kTableBits + 1; l <= code.max_length; ++l)
    if (code.count[l])
      code.longs[code.long_count++] = {code.first_code[l] << (64 - l), code.first_index[l], l};
  code.symbols.resize(at);
  uint32_t next[kMaxCodeLength + 1];
  std::copy(std::begin(code.first_index), std::end(code.first_index), next);
  for (uint32_t r : code.read) code.symbols[next[r & 63]++] = r >> 6;

  // Each code of up to kTableBits fills the entries it is the prefix of; the rest begin longer
  // codes (a complete code covers every entry one way or the other).
  std::fill(std::begin(code.table), std::end(code.table), Entry{});
  for (int l = 1; l <= std::min(kTableBits, code.max_length); ++l)
    for (uint32_t i = 0; i < code.count[l]; ++i) {
      const uint32_t symbol = code.symbols[code.first_index[l] + i];
      Entry e;
      e.first = uint16_t(symbol);
      e.first_length = e.bits = uint8_t(l);
      e.values = 1;
      e.kind = symbol == code.run_symbol ? kRun : kLiterals;
      const uint64_t from = (code.first_code[l] + i) << (kTableBits - l);
      std::fill(code.table + from, code.table + from + (uint64_t(1) << (kTableBits - l)), e);
    }
  // A second value where the next code fits in the bits left (its entry's first symbol does
  // not change as entries gain seconds, so the table is read as it is filled).
  constexpr uint32_t mask = (1u << kTableBits) - 1;
  for (uint32_t i = 0; i <= mask; ++i) {
    Entry& e = code.table[i];
    if (e.kind != kLiterals) continue;
    const Entry& next_entry = code.table[(i << e.first_length) & mask];
    if (next_entry.kind != kLiterals || e.first_length + next_entry.first_length > kTableBits)
      continue;
    e.second = next_entry.first;
    e.bits = uint8_t(e.first_length + next_entry.first_length);
    e.values = 2;
  }
  return true;
}

// 64 bits of the stream from bit `pos`, zeros past its `bytes` bytes.
uint64_t window_at(const uint8_t* s, size_t bytes, uint64_t pos) {
  const size_t b = size_t(pos >> 3);
  const unsigned k = unsigned(pos & 7);
  uint8_t buffer[9] = {};
  if (b < bytes) std::memcpy(buffer, s + b, std::min<size_t>(9, bytes - b));
  const uint64_t v = load_big_endian64(buffer) << k;
  return k ? v | buffer[8] >> (8 - k) : v;
}

// One code at bit `pos` (a literal, a run, or a long code), with every bound checked.
bool decode_one(const Code& code, const uint8_t* s, uint64_t bits, uint64_t& pos, uint16_t* out,
                uint16_t*& o, uint16_t* end, const char** why) {
  const size_t bytes = size_t((bits + 7) / 8);
  const uint64_t w = window_at(s, bytes, pos);
  const Entry& e = code.table[w >> (64 - kTableBits)];
  uint32_t symbol = e.first;
  int length = e.first_length;
  if (e.kind == kRun) {
    symbol = code.run_symbol;
  } else if (e.kind == kLong) {
    length = 0;
    for (int l = kTableBits + 1; l <= code.max_length; ++l) {
      if (!code.count[l]) continue;
      const uint64_t v = w >> (64 - l);
      if (v < code.first_code[l]) continue;
      if (v - code.first_code[l] >= code.count[l]) break;
      symbol = code.symbols[code.first_index[l] + uint32_t(v - code.first_code[l])];
      length = l;
      break;
    }
    if (!length) {
      *why = "bits that are no code of the table";
      return false;
    }
  }
  if (pos + uint64_t(length) > bits) {
    *why = "a code past the block's last bit";
    return false;
  }
  pos += uint64_t(length);
  if (symbol != code.run_symbol) {
    *o++ = uint16_t(symbol);
    return true;
  }
  if (pos + 8 > bits) {
    *why = "a run's length past the block's last bit";
    return false;
  }
  const uint32_t repeats = uint32_t(window_at(s, bytes, pos) >> 56);
  pos += 8;
  if (o == out) {
    *why = "a run with no value before it";
    return false;
  }
  if (repeats > uint64_t(end - o)) {
    *why = "a run past the values expected";
    return false;
  }
  std::fill(o, o + repeats, o[-1]);
  o += repeats;
  return true;
}

// One block being decoded: its code, its bits, how far it has got, and where its values go.
struct Stream {
  const Code* code = nullptr;
  const uint8_t* s = nullptr;  // the first byte of the bits
  uint64_t bits = 0, pos = 0;
  uint16_t *out = nullptr, *o = nullptr, *end = nullptr;
  const char* why = nullptr;
  bool failed = false;
  bool done() const { return failed || o == end; }
};

// The header, the code table and the bounds: false (with `why`) for a block that cannot be
// decoded at all.
bool start_stream(Code& code, const uint8_t* data, size_t size, uint16_t* out, size_t count,
                  Stream& st) {
  st = Stream{};
  st.code = &code;
  st.out = st.o = out;
  st.end = out + count;
  if (size < kHeaderBytes) {
    if (count == 0) return true;
    st.why = "the Huffman block is shorter than its header";
    return false;
  }
  const uint32_t low = load_little_endian32(data), high = load_little_endian32(data + 4);
  st.bits = load_little_endian32(data + 12);
  if (low >= kSymbolRange || high >= kSymbolRange || low > high) {
    st.why = "the code table's symbol range is impossible";
    return false;
  }
  st.s = data + kHeaderBytes;
  const uint8_t* const end = data + size;
  if (!read_code(st.s, end, low, high, code, &st.why)) return false;
  if ((st.bits + 7) / 8 > uint64_t(end - st.s)) {
    st.why = "the Huffman data is cut short";
    return false;
  }
  return true;
}

// One step of the decoding: four table look-ups, a long code, or one careful symbol. Inlined,
// so that two streams' steps in a row are two chains of dependent loads the CPU runs side by
// side.
__attribute__((always_inline)) inline void advance(Stream& st) {
  const Code& code = *st.code;
  const Entry* table = code.table;
  // Four look-ups of at most kTableBits each from one read of at least 57 bits, while the read
  // stays inside the block's bits and two values a look-up stay inside `out`.
  if (st.pos + 64 <= st.bits && st.end - st.o >= 8) {
    uint64_t w = load_big_endian64(st.s + (st.pos >> 3)) << (st.pos & 7);
    unsigned used = 0;
    int k = 0;
    uint16_t* o = st.o;
    for (; k < 4; ++k) {
      uint64_t e;
      std::memcpy(&e, table + (w >> (64 - kTableBits)), sizeof e);
      if (e & kKindBits) break;
      const uint32_t pair = uint32_t(e >> 32);
      std::memcpy(o, &pair, sizeof pair);
      o += (e >> 8) & 0xff;
      w <<= (e & 63);
      used += unsigned(e) & 0xff;
    }
    st.o = o;
    st.pos += used;
    if (k == 4) return;
    // A code longer than the table, from a window of at least 57 bits (longer codes, which a
    // frame of pictures never has, go the careful way).
    if (st.pos + 64 <= st.bits && code.long_count > 0 && code.max_length <= 57) {
      const uint64_t window = load_big_endian64(st.s + (st.pos >> 3)) << (st.pos & 7);
      if (table[window >> (64 - kTableBits)].kind == kLong) {
        const Code::Long* l = code.longs;
        const Code::Long* const last = code.longs + code.long_count - 1;
        while (window < l->base && l < last) ++l;
        const uint64_t id = (window - l->base) >> (64 - l->length);
        if (window >= l->base && id < code.count[l->length]) {
          const uint32_t symbol = code.symbols[l->first_index + uint32_t(id)];
          if (symbol != code.run_symbol) {
            *st.o++ = uint16_t(symbol);
            st.pos += uint64_t(l->length);
            return;
          }
        }
      }
    }
  }
  if (!decode_one(code, st.s, st.bits, st.pos, st.out, st.o, st.end, &st.why)) st.failed = true;
}

// After the last value: as OpenEXR's decoder, every bit a code's (a corrupt block that happens
// to fill the values leaves some over, or runs out of them).
bool finish_stream(Stream& st, const char** why) {
  while (!st.done()) advance(st);
  if (!st.failed && st.pos != st.bits) {
    st.why = "bits left over after the values expected";
    st.failed = true;
  }
  if (st.failed) *why = st.why;
  return !st.failed;
}

// With this thread's buffers passed in (HDRCAST_NOT_SPECIALISED, piz_huffman.h).
HDRCAST_NOT_SPECIALISED bool decode_with(Code& code, const uint8_t* data, size_t size,
                                         uint16_t* out, size_t count, const char** why) {
  Stream st;
  if (!start_stream(code, data, size, out, count, st)) {
    *why = st.why;
    return false;
  }
  return finish_stream(st, why);
}

HDRCAST_NOT_SPECIALISED void decode_two_with(Code& code_a, Code& code_b, PizHuffmanBlock& a,
                                             PizHuffmanBlock& b) {
  Stream sa, sb;
  const bool started_a = start_stream(code_a, a.data, a.size, a.out, a.count, sa);
  const bool started_b = start_stream(code_b, b.data, b.size, b.out, b.count, sb);
  sa.failed = !started_a;
  sb.failed = !started_b;
  while (!sa.done() && !sb.done()) {
    advance(sa);
    advance(sb);
  }
  a.ok = finish_stream(sa, &a.why);
  b.ok = finish_stream(sb, &b.why);
}

// This thread's two codes: one for a block alone, both for a pair.
Code* thread_codes() {
  thread_local Code codes[2];
  return codes;
}

}  // namespace

bool decode_piz_huffman(const uint8_t* data, size_t size, uint16_t* out, size_t count,
                        const char** why) {
  return decode_with(thread_codes()[0], data, size, out, count, why);
}

void decode_two_piz_huffman(PizHuffmanBlock& a, PizHuffmanBlock& b) {
  Code* codes = thread_codes();
  decode_two_with(codes[0], codes[1], a, b);
}

}  // namespace hdrcast
