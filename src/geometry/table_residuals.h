// Format 13's table residuals (FORMAT.md 6.6): format 7's classes, refine bit and bypass
// fields, but the class and refine bit are one symbol of a static rANS table per context
// (entropy/rans.h), written at the front of the section, instead of 3-4 adaptive decisions;
// the contexts are format 7's plus how the vertex was predicted (predict.h's PredictionKind).
// The adaptive models of format 7 settle near fixed frequencies after a few hundred values per
// context (their rate is 1 / (hits + 1.5)); a large mesh loses little by fixing them up front
// and decodes a class in one lookup. Small meshes keep format 7's coding (the tables' bytes
// would cost more than the models learn), and so do meshes whose residuals change regime along
// the conquest, which only adaptive models follow (the encoder codes both ways in one pass and
// keeps the smaller, geometry_codec.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/byte_io.h"
#include "entropy/rans.h"
#include "geometry/predict.h"
#include "geometry/pivot_residuals.h"
#include "quadzip/types.h"

namespace quadzip::geom {

// Symbols: class 0, class 1, then (class k, refine bit) for k = 2..62 as 2k - 2 + refine.
inline constexpr int kTableSymbols = 2 * kMaxClass;
// (prediction kind, coordinate, capped pivot); the first kind's contexts are the first
// kTableBase, and a context of another kind may share the table of the first kind's context
// of its coordinate and pivot (a symbol count of kSharedTable; FORMAT.md 6.6), which the
// encoder does where that costs fewer bits than a table of its own.
inline constexpr int kTableBase = 3 * kClassContexts;
inline constexpr int kTableContexts = kPredictionKinds * kTableBase;
inline constexpr int kSharedTable = kTableSymbols + 1;

constexpr int table_symbol(int k, int refine) { return k < 2 ? k : 2 * k - 2 + refine; }
constexpr int symbol_class(int s) { return s < 2 ? s : (s + 2) >> 1; }
constexpr int table_context(int kind, int c, int pivot) {
  return (kind * 3 + c) * kClassContexts + std::min(pivot, kClassContexts - 1);
}

// Both sides' state. The encoder collects the symbols and the vertices' prediction kinds during
// its pass (the contexts follow from them) and writes tables and stream after it; the decoder
// reads them before its pass and decodes one symbol per value.
struct TableResiduals {
  TableResiduals();
  ~TableResiduals();  // (Built is complete only in the .cpp)

  int prev[3] = {0, 0, 0};  // last class per coordinate, as format 7's pivots

  // Encoder: per value its symbol, per vertex how it was predicted.
  std::vector<uint8_t> symbols, kinds;
  // The tables (range-coded), then a varint length and the rANS stream.
  void write(core::ByteWriter& out);
  // The tables built from the symbols (by write()).
  struct Built;
  std::unique_ptr<Built> built;
  const Built& build();

  // Decoder: a table per context that has its own; a sharing context points at its kind-0 one.
  // A slot's symbol is found from the symbol at the start of its 16-slot bucket and a short
  // scan (rarely a step): 0.75 KB per table instead of 4.6 KB for a slot-indexed array, whose
  // 60-100 tables put a 100k-quad mesh's decode peak above 1.5x its arrays.
  static constexpr int kBucketBits = 4;
  struct Table {
    std::array<uint8_t, (entropy::kRansTableTotal >> kBucketBits)> bucket;  // symbol at slot 16 b
    std::array<uint32_t, kTableSymbols + 1> start_freq;  // start << 16 | frequency; then start 4096
    int symbol(uint32_t slot) const {
      int s = bucket[slot >> kBucketBits];
      while ((start_freq[size_t(s) + 1] >> 16) <= slot) ++s;
      return s;
    }
  };
  std::vector<std::unique_ptr<Table>> tables;
  std::array<const Table*, kTableContexts> table_of{};  // null: a context no encoder used
  std::optional<entropy::RansReader> rans;
  int turn = 0;  // which of the two states codes the next symbol
  // Reads tables and stream; the error of a bad or truncated table.
  std::optional<Status> read(core::ByteReader& in);
  bool ran_out() const { return rans && rans->overrun() > 0; }
};

// One residual value of coordinate c after class `pivot`, of a vertex predicted as `kind`;
// returns its class, or -1 for a context no table covers (a corrupt stream).
template <class Io>
int code_table_value(Io& io, TableResiduals& m, int kind, int c, int pivot, int64_t& e) {
  int k, refine;
  uint64_t mag = 0;
  if constexpr (Io::kEncoding) {
    mag = e < 0 ? 0 - uint64_t(e) : uint64_t(e);
    k = int(std::bit_width(mag));
    refine = k >= 2 ? int((mag >> (k - 2)) & 1) : 0;
    m.symbols.push_back(uint8_t(table_symbol(k, refine)));
  } else {
    const TableResiduals::Table* t = m.table_of[size_t(table_context(kind, c, pivot))];
    if (!t) return -1;
    const int w = m.turn;
    m.turn ^= 1;
    const int s = t->symbol(m.rans->slot(w));
    const uint32_t sf = t->start_freq[s];
    m.rans->advance(w, sf >> 16, sf & 0xffff);
    k = symbol_class(s);
    refine = s & 1;
  }
  if (k == 0) {
    e = 0;
    return 0;
  }
  code_sign_and_low_bits(io, k, refine, mag, e);
  return k;
}

template <class Io>
bool code_table_residual(Io& io, TableResiduals& m, int64_t e[3], PredictionKind kind) {
  if constexpr (Io::kEncoding) m.kinds.push_back(kind);
  for (int c = 0; c < 3; ++c) {
    const int k = code_table_value(io, m, kind, c, c == 0 ? m.prev[0] : m.prev[c - 1], e[c]);
    if (k < 0) return false;
    m.prev[c] = k;
  }
  return true;
}

}  // namespace quadzip::geom
