// Snapshot output under MPI: every rank passes a scrambled, uneven share of the ids (some rank
// none at all when there are several), and the file must hold every row in id order with the
// rank that owned it, whatever the rank count.
#include <gtest/gtest.h>
#include <mpi.h>
#include <stdlib.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "hybridsph/case.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/scene.hpp"
#include "support/run_support.hpp"

namespace hybridsph {
namespace {

namespace fs = std::filesystem;

int my_rank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int num_ranks() {
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

/// The value every test expects in component `c` of field `f` of row `id` of group `g`: all
/// distinct and exactly representable, so rows compare with ==.
double expected(int g, int f, std::int64_t id, int c) {
  return 1e5 * g + 1e3 * f + static_cast<double>(id) + 0.25 * c;
}

/// Which rank passes which id: ids shuffled, then cut in uneven pieces (rank r gets a share
/// proportional to r + 1), except that `empty_rank` gets none (-1: every rank gets some).
std::vector<int> scrambled_owners(std::int64_t count, int nranks, unsigned seed, int empty_rank) {
  std::vector<std::int64_t> order(static_cast<std::size_t>(count));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 random(seed);
  std::shuffle(order.begin(), order.end(), random);
  std::vector<int> weight(static_cast<std::size_t>(nranks));
  for (int r = 0; r < nranks; ++r)
    weight[static_cast<std::size_t>(r)] = r == empty_rank ? 0 : r + 1;
  const int total = std::accumulate(weight.begin(), weight.end(), 0);
  std::vector<int> owner(static_cast<std::size_t>(count));
  std::int64_t position = 0;
  int cumulative = 0;
  for (int r = 0; r < nranks; ++r) {
    cumulative += weight[static_cast<std::size_t>(r)];
    const std::int64_t end = count * cumulative / total;
    for (; position < end; ++position) owner[static_cast<std::size_t>(order[position])] = r;
  }
  return owner;
}

struct GroupSpec {
  std::string name;
  std::int64_t count;
  std::vector<std::pair<std::string, int>> fields;  ///< name, components
};

/// The rows of `spec` that `rank` owns, in scrambled order, with the expected values.
SnapshotGroup make_group(int g, const GroupSpec& spec, const std::vector<int>& owner, int rank) {
  SnapshotGroup group{spec.name, spec.count, {}, {}};
  std::vector<std::int64_t> ids;
  for (std::int64_t id = 0; id < spec.count; ++id)
    if (owner[static_cast<std::size_t>(id)] == rank) ids.push_back(id);
  std::mt19937 random(static_cast<unsigned>(17 + rank));
  std::shuffle(ids.begin(), ids.end(), random);
  group.id = ids;
  for (std::size_t f = 0; f < spec.fields.size(); ++f) {
    SnapshotField field{spec.fields[f].first, spec.fields[f].second, {}};
    for (const auto id : ids)
      for (int c = 0; c < field.ncomp; ++c)
        field.data.push_back(expected(g, static_cast<int>(f), id, c));
    group.fields.push_back(field);
  }
  return group;
}

const GroupSpec kFluid{"fluid", 41, {{"position", 3}, {"velocity", 3}, {"density", 1}}};
const GroupSpec kWall{"wall", 2, {{"position", 3}, {"normal", 3}, {"mass", 1}}};  // N < P at 3

/// Checks one group read back from `file` against what make_group() passed.
void expect_group(const fs::path& file, int g, const GroupSpec& spec,
                  const std::vector<int>& owner) {
  SCOPED_TRACE("group " + spec.name);
  const SnapshotData data = read_snapshot(file, spec.name);
  ASSERT_EQ(data.count, spec.count);
  std::vector<std::string> names{"id", "rank"};
  for (const auto& [name, ncomp] : spec.fields) names.push_back(name);
  std::vector<std::string> got = data.names;
  std::sort(names.begin(), names.end());
  std::sort(got.begin(), got.end());
  ASSERT_EQ(got, names);

  const auto& id = data.field("id");
  const auto& rank = data.field("rank");
  for (std::int64_t row = 0; row < spec.count; ++row) {
    const auto r = static_cast<std::size_t>(row);
    EXPECT_EQ(id[r], static_cast<double>(row)) << "row " << row;
    EXPECT_EQ(rank[r], owner[r]) << "row " << row;
  }
  for (std::size_t f = 0; f < spec.fields.size(); ++f) {
    const auto& [name, ncomp] = spec.fields[f];
    const auto at = std::find(data.names.begin(), data.names.end(), name) - data.names.begin();
    ASSERT_EQ(data.ncomp[static_cast<std::size_t>(at)], ncomp) << name;
    const auto& values = data.field(name);
    for (std::int64_t row = 0; row < spec.count; ++row)
      for (int c = 0; c < ncomp; ++c)
        ASSERT_EQ(values[static_cast<std::size_t>(row * ncomp + c)],
                  expected(g, static_cast<int>(f), row, c))
            << name << " row " << row << " component " << c;
  }
}

std::vector<fs::path> leftovers(const fs::path& dir) {
  std::vector<fs::path> tmp;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".tmp") tmp.push_back(entry.path());
  return tmp;
}

/// A fresh directory that every rank agrees on (rank 0 makes it), removed afterwards.
class OutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name;
    if (my_rank() == 0) {
      std::string pattern = (fs::temp_directory_path() / "hybridsph_output_XXXXXX").string();
      if (mkdtemp(pattern.data()) != nullptr) name = pattern;
    }
    int length = static_cast<int>(name.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
    name.resize(static_cast<std::size_t>(length));
    MPI_Bcast(name.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
    ASSERT_FALSE(name.empty()) << "cannot create a temporary directory";
    dir_ = name;
  }
  void TearDown() override {
    MPI_Barrier(MPI_COMM_WORLD);
    if (my_rank() == 0 && !dir_.empty()) fs::remove_all(dir_);
  }

  std::vector<SnapshotGroup> my_groups(bool with_wall) const {
    std::vector<SnapshotGroup> groups{make_group(0, kFluid, fluid_owner_, my_rank())};
    if (with_wall) groups.push_back(make_group(1, kWall, wall_owner_, my_rank()));
    return groups;
  }

  fs::path dir_;
  // Fluid: rank 1 passes nothing from 3 ranks on; walls: rank 0 passes nothing from 2 on.
  std::vector<int> fluid_owner_ =
      scrambled_owners(kFluid.count, num_ranks(), 3, num_ranks() >= 3 ? 1 : -1);
  std::vector<int> wall_owner_ =
      scrambled_owners(kWall.count, num_ranks(), 5, num_ranks() >= 2 ? 0 : -1);
};

TEST_F(OutputTest, RoundTripPutsEveryRowInIdOrderWithItsOwner) {
  const std::set<int> owners(fluid_owner_.begin(), fluid_owner_.end());
  const int empty_ranks = num_ranks() >= 3 ? 1 : 0;
  ASSERT_EQ(static_cast<int>(owners.size()), num_ranks() - empty_ranks)
      << "the fluid should come from every rank but the empty one";
  const SnapshotInfo info{7, 0.375, 1234, 2};
  const fs::path file = write_snapshot(MPI_COMM_WORLD, dir_, info, my_groups(true));
  EXPECT_EQ(file, dir_ / "snapshot_00007.h5");
  ASSERT_TRUE(fs::exists(file));
  EXPECT_TRUE(leftovers(dir_).empty()) << leftovers(dir_).front();

  const SnapshotData data = read_snapshot(file, "fluid");
  EXPECT_EQ(data.time, 0.375);
  EXPECT_EQ(data.step, 1234);
  EXPECT_EQ(data.dimension, 2);
  expect_group(file, 0, kFluid, fluid_owner_);
  expect_group(file, 1, kWall, wall_owner_);
}

TEST_F(OutputTest, XdmfDescribesBothGroupsWithRelativeNames) {
  write_snapshot(MPI_COMM_WORLD, dir_, {3, 1.5, 30, 3}, my_groups(true));
  const std::string xmf = read_text(dir_ / "snapshot_00003.xmf");
  EXPECT_EQ(count_of(xmf, "TopologyType=\"Polyvertex\""), 2u);
  EXPECT_EQ(count_of(xmf, "NumberOfElements=\"41\""), 1u);
  EXPECT_EQ(count_of(xmf, "NumberOfElements=\"2\""), 1u);
  EXPECT_EQ(count_of(xmf, "CollectionType=\"Spatial\""), 1u);
  EXPECT_NE(xmf.find(">snapshot_00003.h5:/fluid/position<"), std::string::npos);
  EXPECT_NE(xmf.find(">snapshot_00003.h5:/wall/normal<"), std::string::npos);
  EXPECT_NE(xmf.find("<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"),
            std::string::npos);
  EXPECT_NE(xmf.find("<Attribute Name=\"density\" AttributeType=\"Scalar\" Center=\"Node\">"),
            std::string::npos);
  EXPECT_NE(xmf.find("<Time Value=\"1.5\"/>"), std::string::npos);
  EXPECT_EQ(xmf.find(dir_.string()), std::string::npos) << "absolute path in the .xmf";
}

TEST_F(OutputTest, WithoutWallsThereIsNoWallGroupAndRewritingReplacesTheFile) {
  write_snapshot(MPI_COMM_WORLD, dir_, {0, 1.0, 10, 3}, my_groups(true));
  const fs::path file = write_snapshot(MPI_COMM_WORLD, dir_, {0, 2.0, 20, 3}, my_groups(false));
  EXPECT_EQ(read_snapshot(file, "fluid").time, 2.0);
  expect_group(file, 0, kFluid, fluid_owner_);
  EXPECT_THROW(read_snapshot(file, "wall"), std::runtime_error);
  EXPECT_EQ(read_text(dir_ / "snapshot_00000.xmf").find("/wall/"), std::string::npos);
  EXPECT_TRUE(leftovers(dir_).empty());
}

TEST_F(OutputTest, SeriesIsATemporalCollectionOfTheFluidAndWallsTheLastWalls) {
  const std::vector<SnapshotInfo> infos{{0, 0.0, 0, 3}, {1, 0.5, 50, 3}, {2, 1.25, 125, 3}};
  for (const auto& info : infos) write_snapshot(MPI_COMM_WORLD, dir_, info, my_groups(true));
  if (my_rank() == 0) write_series(dir_, infos, my_groups(true));
  MPI_Barrier(MPI_COMM_WORLD);

  const std::string series = read_text(dir_ / "series.xmf");
  EXPECT_EQ(count_of(series, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count_of(series, "<Grid Name=\"fluid\" GridType=\"Uniform\">"), 3u);
  for (const auto* time : {"\"0\"", "\"0.5\"", "\"1.25\""})
    EXPECT_EQ(count_of(series, std::string("<Time Value=") + time), 1u) << time;
  for (const auto* h5 : {"snapshot_00000.h5", "snapshot_00001.h5", "snapshot_00002.h5"})
    EXPECT_NE(series.find(std::string(">") + h5 + ":/fluid/position<"), std::string::npos);
  EXPECT_EQ(series.find("/wall/"), std::string::npos);
  EXPECT_LT(series.size(), 8000u) << "series.xmf should reference the data, not hold it";

  const std::string walls = read_text(dir_ / "walls.xmf");
  EXPECT_NE(walls.find(">snapshot_00002.h5:/wall/position<"), std::string::npos);
  EXPECT_EQ(walls.find("/fluid/"), std::string::npos);
  EXPECT_TRUE(leftovers(dir_).empty());
}

TEST_F(OutputTest, BadInputOnOneRankThrowsOnEveryRankAndWritesNothing) {
  auto out_of_range = my_groups(true);
  if (my_rank() == 0) {
    out_of_range[0].id.push_back(kFluid.count);  // one row too many, with a bad id
    for (auto& field : out_of_range[0].fields)
      field.data.insert(field.data.end(), static_cast<std::size_t>(field.ncomp), 0.0);
  }
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, {1, 0, 0, 3}, out_of_range),
               std::runtime_error);

  auto duplicated = my_groups(false);  // id 0 twice and id 1 missing, both in rank 0's block
  for (auto& id : duplicated[0].id)
    if (id == 1) id = 0;
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, {2, 0, 0, 3}, duplicated), std::runtime_error);

  auto missing = my_groups(false);  // nobody passes id 1
  auto& fluid = missing[0];
  const auto at = std::find(fluid.id.begin(), fluid.id.end(), 1) - fluid.id.begin();
  if (at < static_cast<std::ptrdiff_t>(fluid.id.size())) {
    fluid.id.erase(fluid.id.begin() + at);
    for (auto& field : fluid.fields)
      field.data.erase(field.data.begin() + at * field.ncomp,
                       field.data.begin() + (at + 1) * field.ncomp);
  }
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, {3, 0, 0, 3}, missing), std::runtime_error);

  auto missing_position = my_groups(false);
  missing_position[0].fields.erase(missing_position[0].fields.begin());
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, {4, 0, 0, 3}, missing_position),
               std::runtime_error);

  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(OutputTest, EmptyGroupIsWrittenWithZeroRows) {
  const GroupSpec empty{"wall", 0, {{"position", 3}}};
  std::vector<SnapshotGroup> groups{make_group(0, kFluid, fluid_owner_, my_rank()),
                                    make_group(1, empty, {}, my_rank())};
  const fs::path file = write_snapshot(MPI_COMM_WORLD, dir_, {4, 0, 0, 3}, groups);
  EXPECT_EQ(read_snapshot(file, "wall").count, 0);
  expect_group(file, 0, kFluid, fluid_owner_);
}

TEST_F(OutputTest, RootAttributesRoundTripWithTheirTypes) {
  const SnapshotInfo info{5,
                          0.5,
                          50,
                          2,
                          {{"method", std::string("wcsph")},
                           {"dx", 0.05},
                           {"n_fluid", std::int64_t{41}},
                           {"method.gamma", std::string("7")}}};
  const fs::path file = write_snapshot(MPI_COMM_WORLD, dir_, info, my_groups(true));
  const SnapshotData data = read_snapshot(file, "fluid");
  const auto& a = data.attributes;
  ASSERT_EQ(a.size(), 7u) << "time, step, dimension and the four passed";
  EXPECT_EQ(std::get<std::string>(a.at("method")), "wcsph");
  EXPECT_EQ(std::get<double>(a.at("dx")), 0.05);
  EXPECT_EQ(std::get<std::int64_t>(a.at("n_fluid")), 41);
  EXPECT_EQ(std::get<std::string>(a.at("method.gamma")), "7");
  EXPECT_EQ(std::get<double>(a.at("time")), 0.5);
  EXPECT_EQ(std::get<std::int64_t>(a.at("step")), 50);
  EXPECT_EQ(std::get<std::int64_t>(a.at("dimension")), 2);
  expect_group(file, 0, kFluid, fluid_owner_);
}

TEST_F(OutputTest, AttributesReservedRepeatedOrDifferentPerRankThrowOnEveryRank) {
  const SnapshotInfo reserved{1, 0, 0, 3, {{"time", 1.0}}};
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, reserved, my_groups(false)),
               std::runtime_error);
  const SnapshotInfo repeated{2, 0, 0, 3, {{"dx", 1.0}, {"dx", 1.0}}};
  EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, repeated, my_groups(false)),
               std::runtime_error);
  if (num_ranks() > 1) {
    const SnapshotInfo differs{3, 0, 0, 3, {{"dx", my_rank() == 0 ? 1.0 : 2.0}}};
    EXPECT_THROW(write_snapshot(MPI_COMM_WORLD, dir_, differs, my_groups(false)),
                 std::runtime_error);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  EXPECT_TRUE(fs::is_empty(dir_));
}

// A real run: every snapshot records the method and what the case resolves to. Expected
// values come from the case file (tests/paraview/tiny_dam_break.yaml: its header derives the
// counts) and from resolve(), which --validate prints for the same case.
TEST_F(OutputTest, SolverSnapshotsRecordTheMethodAndItsResolvedParameters) {
  const Case c =
      parse_case(std::string(HYBRIDSPH_SOURCE_DIR) + "/tests/paraview/tiny_dam_break.yaml",
                 {"time.end=0.005", "output.interval=0"});
  const fs::path run = testing::run_in_temp_dir(c, "attributes");
  ASSERT_FALSE(run.empty());
  const Resolved r = resolve(c);
  for (const char* name : {"snapshot_00000.h5", "snapshot_00001.h5"}) {
    SCOPED_TRACE(name);
    const SnapshotData data = read_snapshot(run / name, "fluid");
    const auto& a = data.attributes;
    const auto text = [&](const std::string& key) { return std::get<std::string>(a.at(key)); };
    const auto number = [&](const std::string& key) { return std::get<double>(a.at(key)); };
    const auto integer = [&](const std::string& key) { return std::get<std::int64_t>(a.at(key)); };
    EXPECT_EQ(text("method"), "wcsph");               // method.type
    EXPECT_EQ(integer("dimension"), 2);               // dimension
    EXPECT_EQ(number("dx"), 0.05);                    // resolution.dx
    EXPECT_DOUBLE_EQ(number("support"), 2.6 * 0.05);  // kernel.support x dx
    EXPECT_EQ(integer("n_fluid"), 48);                // 6 x 8
    EXPECT_EQ(integer("n_wall"), 150);                // (20 + 6) x (12 + 3) - 20 x 12
    EXPECT_EQ(number("c0"), r.c0);
    EXPECT_EQ(number("dt"), r.dt);
    EXPECT_EQ(text("dt_mode"), "cfl");  // time.cfl, no time.dt
    // Every WCSPH parameter, defaults included (WcsphParams, Becker & Teschner 2007).
    EXPECT_EQ(number("method.gamma"), 7.0);
    EXPECT_EQ(number("method.c0"), 0.0);  // not set: derived, the c0 above
    EXPECT_EQ(number("method.v_ref"), 0.0);
    EXPECT_EQ(text("method.clamp_negative_pressure"), "true");
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (my_rank() == 0) fs::remove_all(run);
}

}  // namespace
}  // namespace hybridsph
