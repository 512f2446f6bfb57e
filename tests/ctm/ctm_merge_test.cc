// Counts files, merging, shards and resumption: a sample split any of these
// ways gives the same table file, byte for byte, as building it at once.
#include <atomic>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table_io.h"
#include "core/ctm/counts_to_table.h"
#include "core/ctm/ctm_builder.h"
#include "core/ctm/merge_counts.h"
#include "core/ctm/sampler.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan::ctm {
namespace {

using ::testing::HasSubstr;

constexpr uint64_t kChunk = Sampler::kChunkSize;

BuildOptions FourThree(uint64_t samples, uint64_t first = 0, int threads = 2) {
  BuildOptions o;
  o.states = 4;
  o.symbols = 3;
  o.samples = samples;
  o.first_sample = first;
  o.seed = 11;
  o.step_limit = 2000;
  o.max_length = 12;
  o.threads = threads;
  return o;
}

CtmCounts Build(const BuildOptions& o) {
  absl::StatusOr<BuildResult> r = BuildCtm(o);
  EXPECT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->complete);
  return ToCtmCounts(r->counts, r->provenance);
}

CtmCounts Merge(std::vector<CtmCounts> parts) {
  std::vector<CountsPart> named;
  for (size_t i = 0; i < parts.size(); ++i) {
    named.push_back({absl::StrCat("part", i), std::move(parts[i])});
  }
  absl::StatusOr<CtmCounts> merged = MergeCtmCounts(std::move(named));
  EXPECT_TRUE(merged.ok()) << merged.status();
  return *std::move(merged);
}

TEST(CtmMergeTest, TwoHalvesMergeIntoTheWholeFile) {
  const uint64_t samples = 9 * kChunk + 777;
  const std::string whole = SerializeCtmCounts(Build(FourThree(samples)));
  // An odd split at a chunk boundary, the second half given first.
  CtmCounts first = Build(FourThree(4 * kChunk));
  CtmCounts second = Build(FourThree(samples - 4 * kChunk, 4 * kChunk, 1));
  const std::string merged =
      SerializeCtmCounts(Merge({std::move(second), std::move(first)}));
  EXPECT_EQ(merged, whole);
}

TEST(CtmMergeTest, ShardsMergeIntoTheOneProcessBuild) {
  const uint64_t samples = 10 * kChunk + 5;  // 11 chunks, the last partial
  const CtmCounts whole = Build(FourThree(samples));
  for (int n : {1, 3, 11}) {
    std::vector<CtmCounts> shards;
    uint64_t expected_begin = 0;
    for (int i = 0; i < n; ++i) {
      BuildOptions o = FourThree(samples);
      o.shard_index = i;
      o.shard_count = n;
      absl::StatusOr<CtmSampleRange> range = SampleRangeOf(o);
      ASSERT_TRUE(range.ok());
      EXPECT_EQ(range->begin, expected_begin) << "shard " << i << "/" << n;
      EXPECT_GT(range->end, range->begin);
      expected_begin = range->end;
      shards.push_back(Build(o));
      EXPECT_EQ(shards.back().provenance.samples, range->end - range->begin);
    }
    EXPECT_EQ(expected_begin, samples);
    EXPECT_EQ(SerializeCtmCounts(Merge(std::move(shards))),
              SerializeCtmCounts(whole))
        << n << " shards";
  }
}

TEST(CtmMergeTest, StoppedRunContinuesFromItsCheckpoint) {
  const uint64_t samples = 24 * kChunk;
  const std::string whole = SerializeCtmCounts(Build(FourThree(samples)));
  // Stop the run at its first checkpoint (the cancel flag is read between
  // units), as a preempted pod would be.
  std::atomic<bool> cancel{false};
  std::vector<CtmCounts> checkpoints;
  BuildOptions o = FourThree(samples);
  o.cancel = &cancel;
  o.checkpoint_interval = absl::ZeroDuration();
  o.checkpoint = [&](const CtmCounts& c) {
    checkpoints.push_back(c);
    cancel = true;
    return absl::OkStatus();
  };
  absl::StatusOr<BuildResult> stopped = BuildCtm(o);
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  ASSERT_FALSE(stopped->complete);
  ASSERT_EQ(checkpoints.size(), 1u);
  const CtmSampleRange done = checkpoints[0].provenance.sample_ranges.at(0);
  EXPECT_EQ(done.begin, 0u);
  EXPECT_GT(done.end, 0u);
  EXPECT_LT(done.end, samples);
  EXPECT_EQ(done.end % kChunk, 0u);
  // The checkpoint goes through its file format, then the run goes on.
  absl::StatusOr<CtmCounts> reloaded =
      ParseCtmCounts(SerializeCtmCounts(checkpoints[0]), "checkpoint");
  ASSERT_TRUE(reloaded.ok()) << reloaded.status();
  BuildOptions again = FourThree(samples, 0, 1);
  again.resume = &*reloaded;
  absl::StatusOr<BuildResult> rest = BuildCtm(again);
  ASSERT_TRUE(rest.ok()) << rest.status();
  EXPECT_TRUE(rest->complete);
  EXPECT_EQ(SerializeCtmCounts(ToCtmCounts(rest->counts, rest->provenance)),
            whole);
}

TEST(CtmMergeTest, ResumeRefusesCountsOfAnotherRun) {
  const CtmCounts c = Build(FourThree(2 * kChunk));
  BuildOptions other_seed = FourThree(4 * kChunk);
  other_seed.seed = 12;
  EXPECT_THAT(CheckResume(c, other_seed).message(), HasSubstr("seed 12"));
  BuildOptions other_steps = FourThree(4 * kChunk);
  other_steps.step_limit = 100;
  EXPECT_THAT(CheckResume(c, other_steps).message(), HasSubstr("step limit"));
  BuildOptions later = FourThree(4 * kChunk, 2 * kChunk);
  EXPECT_THAT(CheckResume(c, later).message(), HasSubstr("not a prefix"));
  BuildOptions shorter = FourThree(kChunk);
  EXPECT_THAT(CheckResume(c, shorter).message(), HasSubstr("not a prefix"));
  EXPECT_TRUE(CheckResume(c, FourThree(4 * kChunk)).ok());
}

TEST(CtmMergeTest, RefusesOverlapsOtherSpacesAndExhaustiveCounts) {
  const CtmCounts a = Build(FourThree(3 * kChunk));
  const CtmCounts b = Build(FourThree(3 * kChunk, 2 * kChunk));
  absl::StatusOr<CtmCounts> overlap = MergeCtmCounts({{"a", a}, {"b", b}});
  EXPECT_EQ(overlap.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(overlap.status().message(),
              HasSubstr("a and b both hold machines [131072, 196608) of seed "
                        "11"));

  BuildOptions steps = FourThree(kChunk, 5 * kChunk);
  steps.step_limit = 500;
  absl::StatusOr<CtmCounts> space =
      MergeCtmCounts({{"a", a}, {"c", Build(steps)}});
  EXPECT_THAT(space.status().message(), HasSubstr("step limit 500"));

  BuildOptions exhaustive;
  exhaustive.states = 2;
  exhaustive.symbols = 2;
  exhaustive.exhaustive = true;
  exhaustive.max_length = 12;
  exhaustive.threads = 1;
  absl::StatusOr<BuildResult> e = BuildCtm(exhaustive);
  ASSERT_TRUE(e.ok());
  absl::StatusOr<CtmCounts> whole =
      MergeCtmCounts({{"e", ToCtmCounts(e->counts, e->provenance)}, {"a", a}});
  EXPECT_THAT(whole.status().message(), HasSubstr("e is exhaustive"));

  // Another seed is a disjoint sample: it merges, and says so.
  BuildOptions seed = FourThree(kChunk);
  seed.seed = 99;
  const CtmCounts merged = Merge({a, Build(seed)});
  EXPECT_EQ(merged.provenance.sample_ranges.size(), 2u);
  EXPECT_EQ(merged.provenance.samples, 4 * kChunk);
  EXPECT_THAT(merged.provenance.source, HasSubstr(" + "));
}

TEST(CtmMergeTest, BadShardsAndRangesAreRefused) {
  BuildOptions o = FourThree(3 * kChunk);
  o.shard_index = 0;
  o.shard_count = 4;
  EXPECT_THAT(SampleRangeOf(o).status().message(),
              HasSubstr("at most 3 shards"));
  o.shard_index = 4;
  EXPECT_THAT(SampleRangeOf(o).status().message(), HasSubstr("got 4/4"));
  BuildOptions unaligned = FourThree(kChunk, 1000);
  EXPECT_THAT(BuildCtm(unaligned).status().message(),
              HasSubstr("multiple of 65536"));
}

TEST(CtmCountsFileTest, RoundTripsAndDerivesTheSameValues) {
  const CtmCounts c = Build(FourThree(3 * kChunk + 9));
  const std::string bytes = SerializeCtmCounts(c);
  absl::StatusOr<CtmCounts> back = ParseCtmCounts(bytes, "t");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->counts, c.counts);
  EXPECT_EQ(back->halting_weight, c.halting_weight);
  EXPECT_EQ(back->too_long_weight, c.too_long_weight);
  EXPECT_EQ(back->provenance.sample_ranges, c.provenance.sample_ranges);
  EXPECT_TRUE(back->provenance.mirrored);
  EXPECT_EQ(SerializeCtmCounts(*back), bytes);
  // A counts file loads as a table with the values derived from them.
  absl::StatusOr<CtmTable> table = ParseCtmTable(bytes, "t");
  absl::StatusOr<CtmTable> direct = CtmTable::FromCounts("t", c);
  ASSERT_TRUE(table.ok() && direct.ok());
  EXPECT_EQ(SerializeCtmBinary(*table), SerializeCtmBinary(*direct));
  EXPECT_EQ(table->provenance().sample_ranges, c.provenance.sample_ranges);
}

TEST(CtmCountsFileTest, ValuesOnlyTablesHaveNoCounts) {
  absl::StatusOr<CtmTable> table =
      CtmTable::FromCounts("v", Build(FourThree(kChunk)));
  ASSERT_TRUE(table.ok());
  for (const std::string& bytes :
       {SerializeCtmBinary(*table), SerializeCtmTsv(*table)}) {
    absl::StatusOr<CtmCounts> c = ParseCtmCounts(bytes, "v.kctm");
    EXPECT_EQ(c.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_THAT(c.status().message(), HasSubstr("v.kctm stores CTM values"));
  }
}

TEST(CtmCountsFileTest, CorruptFilesAreRefusedNotTrusted) {
  const std::string bytes = SerializeCtmCounts(Build(FourThree(kChunk)));
  // Every truncation and every single-byte change is refused (the checksum
  // covers everything), never a crash.
  for (size_t n = 0; n < bytes.size(); n += 7) {
    EXPECT_FALSE(ParseCtmCounts(bytes.substr(0, n), "t").ok()) << n;
    std::string flipped = bytes;
    flipped[n] ^= 0x20;
    EXPECT_FALSE(ParseCtmCounts(flipped, "t").ok()) << n;
  }
}

TEST(CtmCountsFileTest, CountsAreRecoveredExactlyFromVersionOneTables) {
  const CtmCounts c = Build(FourThree(5 * kChunk));
  absl::StatusOr<CtmTable> table = CtmTable::FromCounts("old", c);
  ASSERT_TRUE(table.ok());
  // A version-1 file keeps values and the plain provenance only.
  CtmProvenance plain = c.provenance;
  plain.sample_ranges.clear();
  plain.mirrored = false;
  plain.source =
      "kplan-ctm build --states 4 --symbols 3 --samples 327680 "
      "--seed 11 --max_steps 2000 --max_length 12; 3 s on 2 threads";
  CtmCounts stripped = c;
  stripped.provenance = plain;
  absl::StatusOr<CtmTable> old = ParseCtmTable(
      SerializeCtmBinary(*CtmTable::FromCounts("old", stripped)), "old");
  ASSERT_TRUE(old.ok());
  absl::StatusOr<CtmCounts> recovered = RecoverCounts(*old);
  ASSERT_TRUE(recovered.ok()) << recovered.status();
  EXPECT_EQ(recovered->counts, c.counts);
  EXPECT_EQ(recovered->halting_weight, c.halting_weight);
  EXPECT_EQ(recovered->too_long_weight, c.too_long_weight);
  EXPECT_EQ(SerializeCtmCounts(*recovered), SerializeCtmCounts(c));
  // Values that are not from counts of the provenance's halting machines
  // do not round-trip, and are refused rather than approximated.
  CtmCounts inconsistent = stripped;
  inconsistent.provenance.halting += 1;
  absl::StatusOr<CtmTable> off = ParseCtmTable(
      SerializeCtmBinary(*CtmTable::FromCounts("off", inconsistent)), "off");
  ASSERT_TRUE(off.ok());
  EXPECT_THAT(RecoverCounts(*off).status().message(),
              HasSubstr("does not round-trip"));
  EXPECT_THAT(RecoverCounts(*table).status().message(),
              HasSubstr("already has counts"));
}

}  // namespace
}  // namespace kplan::ctm
