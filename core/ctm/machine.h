// Turing machine spaces (n states, m symbols) in the published CTM convention.
//
// States are numbered 0..n-1 here (state 0 is the start state, "state 1" in
// the papers); symbols are 0..m-1 with blank 0. Each of the n*m entries
// (state, read symbol) takes one of 2nm + m choices: write w, move L or R and
// go to a state, or write w and halt without moving. A machine is the n*m
// entries; the space holds (2nm + m)^(nm) machines.
//
// Plain value types; safe to copy and share across threads.
#ifndef KPLAN_CORE_CTM_MACHINE_H_
#define KPLAN_CORE_CTM_MACHINE_H_

#include <array>
#include <cstdint>

#include "absl/numeric/int128.h"
#include "absl/status/statusor.h"
#include "core/complexity/symbols.h"

namespace kplan::ctm {

inline constexpr int kMaxStates = 8;
inline constexpr int kMaxSymbols = kMaxAlphabet;
inline constexpr int kMaxEntries = kMaxStates * kMaxSymbols;

// One entry of a transition table. `next` is stored premultiplied by the
// number of symbols (the table index of the next state's row) so the
// simulator's inner loop needs no multiplication.
struct Transition {
  Symbol write = 0;
  int8_t move = 0;        // -1 left, +1 right, 0 halt (after writing)
  uint16_t next_row = 0;  // next state * symbols
};

using TransitionTable = std::array<Transition, kMaxEntries>;

class MachineSpace {
 public:
  // INVALID_ARGUMENT unless 1 <= states <= kMaxStates and
  // 2 <= symbols <= kMaxSymbols.
  static absl::StatusOr<MachineSpace> Create(int states, int symbols);

  int states() const { return states_; }
  int symbols() const { return symbols_; }
  int entries() const { return states_ * symbols_; }
  // 2nm + m.
  int choices() const { return 2 * states_ * symbols_ + symbols_; }
  // choices()^entries(), saturated at the largest uint128.
  absl::uint128 machines() const;
  // choices()^k as uint64; REQUIRES: the power fits (see FitsInUint64).
  uint64_t Power(int k) const;
  // Whether choices()^entries() < 2^63, the bound for exhaustive counts.
  bool FitsInUint64() const;

  // Decodes choice c in [0, choices()): c < m halts writing c; otherwise
  // c - m = (next * 2 + dir) * m + write with dir 0 = L, 1 = R.
  Transition Decode(int choice) const {
    Transition t;
    if (choice < symbols_) {
      t.write = static_cast<Symbol>(choice);
      return t;
    }
    const int c = choice - symbols_;
    t.write = static_cast<Symbol>(c % symbols_);
    t.move = ((c / symbols_) % 2) == 0 ? -1 : 1;
    t.next_row = static_cast<uint16_t>((c / (2 * symbols_)) * symbols_);
    return t;
  }

  static Transition Move(Symbol write, int move, int next_state, int symbols) {
    Transition t;
    t.write = write;
    t.move = static_cast<int8_t>(move);
    t.next_row = static_cast<uint16_t>(next_state * symbols);
    return t;
  }

 private:
  MachineSpace(int states, int symbols) : states_(states), symbols_(symbols) {}

  int states_;
  int symbols_;
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_MACHINE_H_
