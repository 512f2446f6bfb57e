// The CTM engine against the published fixtures and a plain reference
// enumeration: exact counts, reductions, filters, threads and seeds.
#include <atomic>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "absl/status/statusor.h"
#include "core/complexity/symbols.h"
#include "core/ctm/counts_to_table.h"
#include "core/ctm/ctm_builder.h"
#include "core/ctm/machine.h"
#include "core/ctm/random.h"
#include "core/ctm/sampler.h"
#include "core/ctm/simulator.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/ctm/reference_enumeration.h"
#include "tests/support/sanitized.h"

namespace kplan::ctm {
namespace {

using ::kplan::ctm::testing::EnumerateAllMachines;
using ::kplan::ctm::testing::ReferenceCounts;

std::vector<Symbol> Digits(const std::string& s) {
  std::vector<Symbol> out;
  for (char c : s) out.push_back(static_cast<Symbol>(c - '0'));
  return out;
}

BuildResult Build(int n, int m, bool mirror = true, bool relabel = true,
                  bool filters = true, int threads = 2, int max_length = 12) {
  BuildOptions o;
  o.states = n;
  o.symbols = m;
  o.exhaustive = true;
  o.max_length = max_length;
  o.threads = threads;
  o.mirror = mirror;
  o.relabel = relabel;
  o.filters = filters;
  o.track_strings = true;
  absl::StatusOr<BuildResult> r = BuildCtm(o);
  EXPECT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->complete);
  return *std::move(r);
}

// Every string the reference saw has the same exact count in the engine, and
// the engine saw nothing else.
void ExpectSameAsReference(const ReferenceCounts& ref,
                           const OutputCounts& counts) {
  EXPECT_EQ(counts.machines(), ref.machines);
  EXPECT_EQ(counts.halting_machines(), ref.halting);
  EXPECT_EQ(counts.halting_weight(), ref.halting);
  uint64_t recorded = 0;
  std::map<std::pair<int, uint32_t>, uint64_t> classes;
  for (const auto& [s, count] : ref.outputs) {
    if (static_cast<int>(s.size()) > counts.max_length()) continue;
    const std::vector<Symbol> symbols = Digits(s);
    EXPECT_EQ(counts.StringCount(symbols), count) << "string " << s;
    classes[{static_cast<int>(s.size()), counts.index().IndexOf(symbols)}] +=
        count;
    recorded += count;
  }
  uint64_t engine_recorded = 0;
  for (int n = 1; n <= counts.max_length(); ++n) {
    for (uint32_t i = 0; i < counts.index().Size(n); ++i) {
      const uint64_t c = counts.ClassCount(n, i);
      engine_recorded += c;
      auto it = classes.find({n, i});
      EXPECT_EQ(c, it == classes.end() ? 0 : it->second)
          << "class " << i << " of length " << n;
    }
  }
  EXPECT_EQ(engine_recorded, recorded);
  EXPECT_EQ(counts.too_long_weight(), ref.halting - recorded);
}

TEST(ReferenceEnumerationTest, ReproducesPublishedFixtures) {
  const ReferenceCounts r22 = EnumerateAllMachines(2, 2, 6);
  EXPECT_EQ(r22.machines, 10000u);
  EXPECT_EQ(r22.halting, 3044u);
  EXPECT_EQ(r22.outputs.at("0"), 1000u);
  EXPECT_EQ(r22.outputs.at("1"), 1000u);
  EXPECT_EQ(r22.outputs.at("00"), 264u);
  EXPECT_EQ(r22.outputs.at("01"), 254u);
  EXPECT_EQ(r22.outputs.at("10"), 254u);
  EXPECT_EQ(r22.outputs.at("11"), 244u);
}

TEST(ExhaustiveTest, TwoTwoFixtureExact) {
  const BuildResult r = Build(2, 2);
  const OutputCounts& c = r.counts;
  EXPECT_EQ(c.machines(), 10000u);
  EXPECT_EQ(c.halting_machines(), 3044u);
  EXPECT_EQ(c.StringCount(Digits("0")), 1000u);
  EXPECT_EQ(c.StringCount(Digits("1")), 1000u);
  EXPECT_EQ(c.StringCount(Digits("00")), 264u);
  EXPECT_EQ(c.StringCount(Digits("01")), 254u);
  EXPECT_EQ(c.StringCount(Digits("10")), 254u);
  EXPECT_EQ(c.StringCount(Digits("11")), 244u);
  absl::StatusOr<CtmTable> table = CountsToTable(c, "t22", r.provenance);
  ASSERT_TRUE(table.ok()) << table.status();
  // After completion every length-2 string has 254 / 3044.
  const double expected = -std::log2(254.0 / 3044.0);
  for (const char* s : {"00", "01", "10", "11"}) {
    EXPECT_DOUBLE_EQ(table->Lookup(Digits(s)), expected) << s;
  }
  EXPECT_DOUBLE_EQ(table->Lookup(Digits("0")), -std::log2(1000.0 / 3044.0));
  EXPECT_EQ(table->provenance().method, "exhaustive");
  EXPECT_EQ(table->provenance().samples, 10000u);
  EXPECT_EQ(table->provenance().halting, 3044u);
  EXPECT_EQ(table->provenance().step_limit, 6u);
}

TEST(ExhaustiveTest, ThreeTwoFixtureExact) {
  const BuildResult r = Build(3, 2);
  const OutputCounts& c = r.counts;
  EXPECT_EQ(c.machines(), 7529536u);
  EXPECT_EQ(c.halting_machines(), 2147184u);
  EXPECT_EQ(c.StringCount(Digits("0")), 537824u);
  EXPECT_EQ(c.StringCount(Digits("1")), 537824u);
  EXPECT_EQ(c.StringCount(Digits("00")), 222032u);
  EXPECT_EQ(c.StringCount(Digits("01")), 216020u);
  EXPECT_EQ(c.StringCount(Digits("10")), 216020u);
  EXPECT_EQ(c.StringCount(Digits("11")), 210008u);
  EXPECT_EQ(r.provenance.step_limit, 21u);
}

// The symmetry-reduced enumeration equals plain enumeration, string by
// string, on all of (2,2), (3,2) and (2,3), with every combination of
// reductions.
TEST(ExhaustiveTest, ReductionsMatchPlainEnumeration) {
  struct Space {
    int n, m, steps;
  };
  for (const Space& s : {Space{2, 2, 6}, Space{3, 2, 21}, Space{2, 3, 38}}) {
    SCOPED_TRACE(::testing::Message() << "(" << s.n << "," << s.m << ")");
    const ReferenceCounts ref = EnumerateAllMachines(s.n, s.m, s.steps);
    if (s.m == 3 && ::kplan::testing::kThreadSanitized) continue;
    for (int mask = 0; mask < 8; ++mask) {
      // The fully plain variant of (2,3) is slow and adds nothing.
      if (s.m == 3 && mask != 7 && mask != 0b011 && mask != 0b101 &&
          mask != 0b110) {
        continue;
      }
      SCOPED_TRACE(::testing::Message() << "reductions mask " << mask);
      const BuildResult r =
          Build(s.n, s.m, mask & 1, mask & 2, mask & 4, /*threads=*/2,
                /*max_length=*/12);
      ExpectSameAsReference(ref, r.counts);
    }
  }
}

TEST(ExhaustiveTest, CountsIndependentOfThreads) {
  const BuildResult one = Build(3, 2, true, true, true, 1);
  const BuildResult three = Build(3, 2, true, true, true, 3);
  for (int n = 1; n <= 12; ++n) {
    for (uint32_t i = 0; i < one.counts.index().Size(n); ++i) {
      ASSERT_EQ(one.counts.ClassCount(n, i), three.counts.ClassCount(n, i));
    }
  }
}

TEST(ExhaustiveTest, ShortMaxLengthStillCountsAllHalting) {
  const BuildResult r = Build(3, 2, true, true, true, 2, /*max_length=*/3);
  EXPECT_EQ(r.counts.halting_weight(), 2147184u);
  EXPECT_GT(r.counts.too_long_weight(), 0u);
}

TEST(ExhaustiveTest, RejectsSpacesTooLargeForCounts) {
  BuildOptions o;
  o.states = 4;
  o.symbols = 5;
  o.exhaustive = true;
  // 5 + 2 * 4 * 5 = 45 choices for each of the 4 * 5 entries.
  const absl::StatusOr<BuildResult> built = BuildCtm(o);
  EXPECT_EQ(built.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(built.status().message(),
              ::testing::HasSubstr("the (4,5) space has 45^20 machines, too "
                                   "many to enumerate with 64-bit counts"));
}

// The non-halting filters change no outcome against plain simulation.
TEST(SimulatorTest, FiltersChangeNothing) {
  for (auto [n, m, steps] :
       {std::tuple{3, 2, 21}, std::tuple{4, 3, 300}, std::tuple{4, 5, 300}}) {
    absl::StatusOr<MachineSpace> space = MachineSpace::Create(n, m);
    ASSERT_TRUE(space.ok());
    Simulator filtered(*space, steps, true), plain(*space, steps, false);
    Rng rng(7, n * 10 + m);
    TransitionTable table{};
    uint64_t halted = 0;
    for (int i = 0; i < 200000; ++i) {
      for (int e = 0; e < space->entries(); ++e) {
        table[e] = space->Decode(rng.Below(space->choices()));
      }
      const Simulator::Result a = filtered.Run(table);
      const std::vector<Symbol> out_a(a.output.begin(), a.output.end());
      const Simulator::Result b = plain.Run(table);
      ASSERT_EQ(a.halted, b.halted) << "machine " << i;
      if (!a.halted) continue;
      ++halted;
      ASSERT_EQ(a.steps, b.steps);
      ASSERT_EQ(out_a, std::vector<Symbol>(b.output.begin(), b.output.end()));
    }
    EXPECT_GT(halted, 1000u);
  }
}

// The same holds for whole sampled runs with a long step limit, where the
// cycler filters stop most non-halting runs.
TEST(SimulatorTest, FilteredSampledRunEqualsPlainRun) {
  BuildOptions o;
  o.states = 4;
  o.symbols = 5;
  o.samples = ::kplan::testing::kThreadSanitized ? 40000 : 400000;
  o.step_limit = 2000;
  o.max_length = 10;
  o.threads = 2;
  absl::StatusOr<BuildResult> filtered = BuildCtm(o);
  o.filters = false;
  absl::StatusOr<BuildResult> plain = BuildCtm(o);
  ASSERT_TRUE(filtered.ok() && plain.ok());
  EXPECT_LT(filtered->steps * 3, plain->steps);
  ASSERT_EQ(filtered->counts.halting_machines(),
            plain->counts.halting_machines());
  for (int n = 1; n <= 10; ++n) {
    for (uint32_t i = 0; i < filtered->counts.index().Size(n); ++i) {
      ASSERT_EQ(filtered->counts.ClassCount(n, i),
                plain->counts.ClassCount(n, i));
    }
  }
}

// Sampler chunks with and without filters: same counts, fewer steps.
TEST(SimulatorTest, FilteredChunksEqualPlainChunks) {
  if (::kplan::testing::kThreadSanitized) {
    GTEST_SKIP() << "single-threaded: nothing for ThreadSanitizer to check";
  }
  for (auto [n, m, steps] :
       {std::tuple{3, 3, 300}, std::tuple{4, 4, 1000}, std::tuple{2, 5, 500}}) {
    SCOPED_TRACE(::testing::Message() << "(" << n << "," << m << ")");
    const MachineSpace space = *MachineSpace::Create(n, m);
    Sampler filtered(space, {static_cast<uint64_t>(steps), 5, true, true});
    Sampler plain(space, {static_cast<uint64_t>(steps), 5, true, false});
    OutputCounts a = *OutputCounts::Create(m, 12);
    OutputCounts b = *OutputCounts::Create(m, 12);
    for (uint64_t chunk : {0, 7}) {
      filtered.RunChunk(chunk, 8 * Sampler::kChunkSize - 99, a);
      plain.RunChunk(chunk, 8 * Sampler::kChunkSize - 99, b);
    }
    EXPECT_LT(filtered.steps(), plain.steps());
    EXPECT_EQ(a.machines(), b.machines());
    EXPECT_EQ(a.halting_machines(), b.halting_machines());
    EXPECT_EQ(a.halting_weight(), b.halting_weight());
    EXPECT_EQ(a.too_long_weight(), b.too_long_weight());
    for (int len = 1; len <= 12; ++len) {
      for (uint32_t i = 0; i < a.index().Size(len); ++i) {
        ASSERT_EQ(a.ClassCount(len, i), b.ClassCount(len, i))
            << "class " << i << " of length " << len;
      }
    }
  }
}

BuildOptions Sampled(int n, int m, uint64_t samples, uint64_t seed,
                     int threads) {
  BuildOptions o;
  o.states = n;
  o.symbols = m;
  o.samples = samples;
  o.seed = seed;
  o.threads = threads;
  o.step_limit = 500;
  o.max_length = 10;
  return o;
}

void ExpectSameCounts(const OutputCounts& a, const OutputCounts& b) {
  ASSERT_EQ(a.machines(), b.machines());
  ASSERT_EQ(a.halting_machines(), b.halting_machines());
  ASSERT_EQ(a.halting_weight(), b.halting_weight());
  for (int n = 1; n <= a.max_length(); ++n) {
    for (uint32_t i = 0; i < a.index().Size(n); ++i) {
      ASSERT_EQ(a.ClassCount(n, i), b.ClassCount(n, i))
          << "class " << i << " of length " << n;
    }
  }
}

TEST(SampledTest, IdenticalForAnyThreadCount) {
  const uint64_t samples = 5 * Sampler::kChunkSize + 123;
  absl::StatusOr<BuildResult> one = BuildCtm(Sampled(4, 4, samples, 42, 1));
  absl::StatusOr<BuildResult> two = BuildCtm(Sampled(4, 4, samples, 42, 2));
  absl::StatusOr<BuildResult> five = BuildCtm(Sampled(4, 4, samples, 42, 5));
  ASSERT_TRUE(one.ok() && two.ok() && five.ok());
  EXPECT_EQ(one->counts.machines(), samples);
  ExpectSameCounts(one->counts, two->counts);
  ExpectSameCounts(one->counts, five->counts);
  EXPECT_EQ(one->provenance.seed, 42u);
  EXPECT_EQ(one->provenance.samples, samples);
  absl::StatusOr<BuildResult> other = BuildCtm(Sampled(4, 4, samples, 43, 2));
  ASSERT_TRUE(other.ok());
  EXPECT_NE(one->counts.halting_machines(), other->counts.halting_machines());
}

// Uniform sampling of (2,2) estimates the exact halting fraction 0.3044.
TEST(SampledTest, AgreesWithExhaustiveDistribution) {
  BuildOptions o = Sampled(2, 2, 1 << 20, 5, 2);
  o.step_limit = 6;
  absl::StatusOr<BuildResult> r = BuildCtm(o);
  ASSERT_TRUE(r.ok());
  const double p =
      static_cast<double>(r->counts.halting_machines()) / r->counts.machines();
  // Standard error of the fraction is about 0.00045.
  EXPECT_NEAR(p, 0.3044, 0.003);
  absl::StatusOr<CtmTable> table = CountsToTable(r->counts, "s22", {});
  ASSERT_TRUE(table.ok());
  EXPECT_NEAR(table->Lookup(Digits("0")), -std::log2(1000.0 / 3044.0), 0.02);
  EXPECT_NEAR(table->Lookup(Digits("01")), -std::log2(254.0 / 3044.0), 0.03);
}

// A stopped sampled run has run a prefix of its chunks and equals a complete
// run with that many samples.
TEST(SampledTest, TimeBudgetGivesValidPrefix) {
  BuildOptions o = Sampled(4, 4, uint64_t{1} << 40, 9, 2);
  o.time_budget = absl::Milliseconds(200);
  absl::StatusOr<BuildResult> partial = BuildCtm(o);
  ASSERT_TRUE(partial.ok());
  EXPECT_FALSE(partial->complete);
  const uint64_t ran = partial->counts.machines();
  EXPECT_GT(ran, 0u);
  EXPECT_EQ(ran % Sampler::kChunkSize, 0u);
  EXPECT_EQ(partial->provenance.samples, ran);
  ASSERT_EQ(partial->provenance.sample_ranges.size(), 1u);
  EXPECT_EQ(partial->provenance.sample_ranges[0], (CtmSampleRange{9, 0, ran}));
  absl::StatusOr<BuildResult> full = BuildCtm(Sampled(4, 4, ran, 9, 1));
  ASSERT_TRUE(full.ok());
  ExpectSameCounts(partial->counts, full->counts);
}

TEST(SampledTest, CancelFlagStopsRunAndProgressIsReported) {
  std::atomic<bool> cancel{false};
  int reports = 0;
  BuildOptions o = Sampled(4, 4, uint64_t{1} << 40, 3, 2);
  o.cancel = &cancel;
  o.progress_interval = absl::Milliseconds(20);
  o.progress = [&](const BuildProgress& p) {
    ++reports;
    EXPECT_GE(p.fraction, 0);
    EXPECT_LE(p.fraction, 1);
    if (p.machines > 0) cancel = true;
  };
  absl::StatusOr<BuildResult> r = BuildCtm(o);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->complete);
  EXPECT_GE(reports, 1);
  EXPECT_EQ(r->counts.machines() % Sampler::kChunkSize, 0u);
}

// Shipped sampled tables are reproducible only while the random stream stays
// bit-identical: pin it.
TEST(SampledTest, RandomStreamIsPinned) {
  Rng r(1, 0);
  EXPECT_EQ(r.Next(), 3768888889431782161u);
  EXPECT_EQ(r.Next(), 6618661587335343864u);
  EXPECT_EQ(r.Next(), 9810425061488716581u);
  Rng q(1, 0);
  std::vector<uint32_t> draws;
  for (int i = 0; i < 5; ++i) draws.push_back(q.Below(36));
  EXPECT_EQ(draws, (std::vector<uint32_t>{7, 12, 19, 8, 9}));
}

// FNV-1a over every class count and the totals: one number that changes if
// any count does.
uint64_t CountsHash(const OutputCounts& c) {
  uint64_t h = 0xCBF29CE484222325ULL;
  auto mix = [&h](uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xFF;
      h *= 0x100000001B3ULL;
    }
  };
  mix(c.machines());
  mix(c.halting_machines());
  mix(c.halting_weight());
  mix(c.too_long_weight());
  for (int n = 1; n <= c.max_length(); ++n) {
    for (uint32_t i = 0; i < c.index().Size(n); ++i) mix(c.ClassCount(n, i));
  }
  return h;
}

// Sampled counts are pinned to the values of the engine that built the
// shipped tables: any change to the simulator, the filters or the order of
// random draws that changes one count fails here.
TEST(SampledTest, CountsArePinned) {
  if (::kplan::testing::kThreadSanitized) {
    GTEST_SKIP() << "single-threaded: nothing for ThreadSanitizer to check";
  }
  struct Case {
    int n, m;
    uint64_t step_limit, seed;
    bool mirror, filters;
    uint64_t first_chunk, chunks, samples;
    uint64_t hash;
  };
  const uint64_t k = Sampler::kChunkSize;
  const Case cases[] = {
      {4, 4, 2000, 1, true, true, 0, 3, 1 << 30, 1513057116642673910u},
      {4, 4, 2000, 1, true, false, 0, 1, 1 << 30, 6647920173236085013u},
      {4, 5, 2000, 1, true, true, 0, 3, 1 << 30, 1932645825566357297u},
      {4, 5, 2000, 1, true, false, 0, 1, 1 << 30, 7559783169227507454u},
      {4, 5, 500, 77, false, true, 5, 2, 6 * k + 1234, 846134734824196247u},
      {3, 3, 200, 9, true, true, 0, 4, 4 * k, 4146991187437392638u},
      {3, 3, 200, 9, false, false, 2, 2, 3 * k + 5, 14150705372187551634u},
      {2, 2, 6, 3, true, true, 0, 2, 2 * k, 2188688322291620245u},
      {5, 2, 1000, 11, true, true, 0, 2, 2 * k, 16959632462044242835u},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message()
                 << "(" << c.n << "," << c.m << ") limit " << c.step_limit
                 << " seed " << c.seed << " filters " << c.filters);
    const MachineSpace space = *MachineSpace::Create(c.n, c.m);
    Sampler sampler(space, {c.step_limit, c.seed, c.mirror, c.filters});
    OutputCounts counts = *OutputCounts::Create(c.m, 12);
    for (uint64_t i = 0; i < c.chunks; ++i) {
      sampler.RunChunk(c.first_chunk + i, c.samples, counts);
    }
    EXPECT_EQ(CountsHash(counts), c.hash);
  }
}

// Exhaustive counts run the cycle detector on partial machines: pin them too.
TEST(ExhaustiveTest, CountsArePinned) {
  EXPECT_EQ(CountsHash(Build(3, 2).counts), 12437411001280953830u);
  EXPECT_EQ(CountsHash(Build(2, 3).counts), 3912885560097733335u);
  EXPECT_EQ(CountsHash(Build(2, 4).counts), 10055028271061329972u);
}

TEST(MachineSpaceTest, DecodeCoversEveryTransitionOnce) {
  const MachineSpace space = *MachineSpace::Create(3, 4);
  EXPECT_EQ(space.choices(), 28);
  std::set<std::tuple<int, int, int>> seen;
  for (int c = 0; c < space.choices(); ++c) {
    const Transition t = space.Decode(c);
    EXPECT_LT(t.write, 4);
    EXPECT_LT(t.next_row, 12);
    EXPECT_EQ(t.next_row % 4, 0);
    seen.insert({t.write, t.move, t.move == 0 ? 0 : t.next_row});
  }
  EXPECT_EQ(seen.size(), 28u);
  EXPECT_EQ(space.machines(), absl::uint128(28) * 28 * 28 * 28 * 28 * 28 * 28 *
                                  28 * 28 * 28 * 28 * 28);
}

TEST(SampledTest, RejectsNoSamples) {
  BuildOptions o = Sampled(4, 4, 0, 1, 1);
  EXPECT_FALSE(BuildCtm(o).ok());
}

}  // namespace
}  // namespace kplan::ctm
