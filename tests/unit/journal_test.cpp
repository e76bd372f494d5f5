#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tests/support.hpp"
#include "uq/store/journal.hpp"

using namespace rdea::uq;

namespace {
SampleRecord done_record(std::size_t index, double y) {
  SampleRecord r;
  r.index = index;
  r.status = SampleStatus::done;
  r.inputs = {0.1 * static_cast<double>(index), -1.0 / 3.0};
  r.scalars = {y};
  r.series = {{1.0, 2.0, y}};
  r.diagnostics = {{"steps", 42.0}};
  r.wall_s = 0.5;
  return r;
}
}  // namespace

TEST_CASE("journal: records read back bitwise, with start counts and failures") {
  const auto dir = rdea::test::fresh_dir("journal");
  const auto path = dir / "journal.jsonl";
  {
    Journal j = Journal::create(path, {{"rdea_journal", 1}, {"study", {{"name", "x"}}}}, false);
    j.started(0);
    j.finished(done_record(0, 0.1 + 0.2));  // 0.30000000000000004 must survive the text round trip
    j.started(2);
    SampleRecord failed;
    failed.index = 2;
    failed.status = SampleStatus::failed;
    failed.error = "diverged at step 17";
    j.finished(failed);
    j.started(1);  // started, never finished: as after a kill
  }
  const JournalContents c = Journal::read(path);
  CHECK(c.header["study"]["name"] == "x");
  REQUIRE(c.records.size() == 3);
  CHECK(c.records[0].status == SampleStatus::done);
  CHECK(c.records[0].scalars[0] == 0.1 + 0.2);
  CHECK(c.records[0].inputs[1] == -1.0 / 3.0);
  CHECK(c.records[0].series[0][2] == 0.1 + 0.2);
  CHECK(c.records[0].diagnostics[0].second == 42.0);
  CHECK(c.records[0].evaluations == 1);
  CHECK(c.records[1].status == SampleStatus::pending);
  CHECK(c.records[1].evaluations == 1);
  CHECK(c.records[2].status == SampleStatus::failed);
  CHECK(c.records[2].error == "diverged at step 17");
  CHECK_FALSE(c.torn_tail);
}

TEST_CASE("journal: a torn last line is dropped and cut off before appending again") {
  const auto dir = rdea::test::fresh_dir("journal-torn");
  const auto path = dir / "journal.jsonl";
  {
    Journal j = Journal::create(path, {{"rdea_journal", 1}}, false);
    j.started(0);
    j.finished(done_record(0, 1.0));
  }
  { std::ofstream(path, std::ios::app) << R"({"i":1,"ok":true,"in":[0.5)"; }  // died mid-write
  JournalContents c = Journal::read(path);
  CHECK(c.torn_tail);
  REQUIRE(c.records.size() == 1);
  {
    Journal j = Journal::reopen(path, c.valid_bytes, false);
    j.started(1);
    j.finished(done_record(1, 2.0));
  }
  c = Journal::read(path);
  CHECK_FALSE(c.torn_tail);
  REQUIRE(c.records.size() == 2);
  CHECK(c.records[1].scalars[0] == 2.0);
}

TEST_CASE("journal: a corrupt line that is not the last is an error, not silently skipped") {
  const auto dir = rdea::test::fresh_dir("journal-corrupt");
  const auto path = dir / "journal.jsonl";
  rdea::test::write_text(path, "{\"rdea_journal\":1}\n{\"s\":0}\ngarbage\n{\"s\":1}\n");
  CHECK_THROWS_WITH_AS(Journal::read(path), doctest::Contains("corrupt at line 3"), std::runtime_error);
  rdea::test::write_text(path, "{\"not\":\"a journal\"}\n");
  CHECK_THROWS_WITH_AS(Journal::read(path), doctest::Contains("not an rdea journal"), std::runtime_error);
}

TEST_CASE("journal: create refuses to overwrite an existing journal") {
  const auto dir = rdea::test::fresh_dir("journal-exists");
  const auto path = dir / "journal.jsonl";
  { Journal j = Journal::create(path, {{"rdea_journal", 1}}, false); }
  CHECK_THROWS_AS(Journal::create(path, {{"rdea_journal", 1}}, false), std::runtime_error);
}

namespace {
/// The journal's lines with the "crc" key removed from line `line` (1-based), or from every
/// result line if `line` is 0.
std::string without_crc(const std::filesystem::path& path, std::size_t line) {
  std::istringstream in(rdea::test::read_text(path));
  std::string text, l;
  for (std::size_t n = 1; std::getline(in, l); ++n) {
    if (line == 0 || n == line) {
      nlohmann::json value = nlohmann::json::parse(l);
      value.erase("crc");
      l = value.dump();
    }
    text += l + "\n";
  }
  return text;
}
}  // namespace

TEST_CASE("journal: a result line without its crc in a checksummed journal is corrupt — a journal without any is read as before") {
  // Before: a line whose "crc" key had been removed was trusted (results.h5 then held an edited
  // value). Lines with checksums elsewhere mean this one lost its own.
  const auto dir = rdea::test::fresh_dir("journal-missing-crc");
  const auto path = dir / "journal.jsonl";
  {
    Journal j = Journal::create(path, {{"rdea_journal", 1}}, false);
    for (std::size_t i = 0; i < 3; ++i) {
      j.started(i);
      j.finished(done_record(i, static_cast<double>(i) + 0.5));
    }
  }
  const std::string intact = rdea::test::read_text(path);
  rdea::test::write_text(path, without_crc(path, 5));  // header, s0, r0, s1, r1: sample 1's result
  JournalContents c = Journal::read(path);
  REQUIRE(c.damaged.size() == 1);
  CHECK(c.damaged[0].first == 5);
  CHECK(c.damaged[0].second == 1);
  REQUIRE(c.records.size() == 3);
  CHECK(c.records[1].status == SampleStatus::pending);  // runs again
  CHECK(c.records[1].evaluations == 1);
  CHECK(c.records[2].status == SampleStatus::done);
  // Written before the checksums (no line has one): every record is used.
  rdea::test::write_text(path, intact);
  rdea::test::write_text(path, without_crc(path, 0));
  c = Journal::read(path);
  CHECK(c.damaged.empty());
  CHECK(c.records[1].status == SampleStatus::done);
  CHECK(c.records[1].scalars[0] == 1.5);
}

TEST_CASE("journal: a symlink at the journal's name is refused with the path named, never followed") {
  const auto dir = rdea::test::fresh_dir("journal-symlink");
  const auto victim = dir / "victim.txt";
  rdea::test::write_text(victim, "keep me\n");
  std::filesystem::create_symlink(victim, dir / "journal.jsonl");
  CHECK_THROWS_WITH_AS(Journal::reopen(dir / "journal.jsonl", 0, false), doctest::Contains("symbolic link"), std::runtime_error);
  CHECK(rdea::test::read_text(victim) == "keep me\n");
  std::filesystem::create_symlink(dir / "nowhere.txt", dir / "dangling.jsonl");
  CHECK_THROWS_WITH_AS(Journal::create(dir / "dangling.jsonl", {{"rdea_journal", 1}}, false),
                       doctest::Contains("dangling.jsonl"), std::runtime_error);
  CHECK_FALSE(std::filesystem::exists(dir / "nowhere.txt"));
}
