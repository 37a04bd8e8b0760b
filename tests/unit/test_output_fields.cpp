// The one table of snapshot columns (hybridsph/io/fields.hpp): the case schema accepts exactly
// its names under output.fields, and snapshot_groups() writes what it says, per group.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "hybridsph/case.hpp"
#include "hybridsph/io/fields.hpp"
#include "methods/registry.hpp"

namespace hybridsph {
namespace {

const std::string kCase = R"(name: fields
dimension: 2
domain: {lo: [0, 0], hi: [1, 1]}
resolution: {dx: 0.1}
fluid: [{box: {lo: [0, 0], hi: [0.5, 0.5]}}]
method: {type: wcsph, c0: 10}
time: {end: 0.1}
)";

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

TEST(OutputFields, EveryTableNameIsAcceptedByTheCaseSchema) {
  const auto names = output_field_names();
  ASSERT_FALSE(names.empty());
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const Case c = parse_case_text(kCase, "fields.yaml", {"output.fields=[" + name + "]"});
    EXPECT_EQ(c.output.fields, std::vector<std::string>{name});
  }
  EXPECT_EQ(std::find(names.begin(), names.end(), "position"), names.end())
      << "position is always written, not listed";
}

TEST(OutputFields, TheSchemaOffersExactlyTheTableNames) {
  try {
    parse_case_text(kCase, "fields.yaml", {"output.fields=[no_such_field]"});
    FAIL() << "an unknown output field was accepted";
  } catch (const CaseError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("expected one of " + joined(output_field_names())), std::string::npos)
        << message;
  }
}

TEST(OutputFields, GroupsHoldTheListedColumnsTheParticlesHave) {
  Particles<2> p;
  p.enable(FieldSet{Field::Density, Field::Acceleration});
  p.push_back(Vec<2>(1.0, 2.0), Vec<2>(3.0, 4.0), 0.5, 1, Kind::Fluid);
  p.push_back(Vec<2>(5.0, 6.0), Vec<2>::Zero(), 0.25, 0, Kind::Wall);
  p.push_back(Vec<2>(7.0, 8.0), Vec<2>(9.0, 10.0), 0.75, 0, Kind::Fluid);
  p.n_local = p.size();
  p.rho = {1001.0, 1000.0, 1002.0};
  // pressure is listed but not allocated (not written); acceleration is allocated but not
  // listed (not written); mass is listed and written for both groups.
  const auto groups = snapshot_groups(p, {"velocity", "density", "pressure", "mass"}, 2, 1);
  ASSERT_EQ(groups.size(), 2u);
  const auto& fluid = groups[0];
  EXPECT_EQ(fluid.name, "fluid");
  EXPECT_EQ(fluid.global_count, 2);
  EXPECT_EQ(fluid.id, (std::vector<std::int64_t>{1, 0}));
  std::vector<std::string> names;
  for (const auto& f : fluid.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"position", "velocity", "density", "mass"}));
  EXPECT_EQ(fluid.fields[0].ncomp, 3);
  EXPECT_EQ(fluid.fields[0].data, (std::vector<double>{1, 2, 0, 7, 8, 0}));  // zero-padded
  EXPECT_EQ(fluid.fields[1].data, (std::vector<double>{3, 4, 0, 9, 10, 0}));
  EXPECT_EQ(fluid.fields[2].data, (std::vector<double>{1001, 1002}));
  EXPECT_EQ(fluid.fields[3].data, (std::vector<double>{0.5, 0.75}));

  const auto& wall = groups[1];
  EXPECT_EQ(wall.name, "wall");
  EXPECT_EQ(wall.id, (std::vector<std::int64_t>{0}));
  names.clear();
  for (const auto& f : wall.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"position", "mass"}));
  EXPECT_EQ(wall.fields[1].data, (std::vector<double>{0.25}));

  EXPECT_EQ(snapshot_groups(p, {}, 2, std::nullopt).size(), 1u) << "no walls: no wall group";
}

// Snapshots record a method's parameters from MethodParams::entries() (io/run_attributes.hpp):
// every registered method must list each key it reads, and nothing else.
TEST(OutputFields, EveryMethodRecordsEachOfItsParameters) {
  for (const auto* room : methods()) {
    SCOPED_TRACE(room->name());
    const Case c = parse_case_text(
        kCase, "fields.yaml",
        {std::string("method={type: ") + room->name() + "}", "fluid[0].pressure=1"});
    ASSERT_TRUE(c.method.params);
    std::vector<std::string> listed;
    for (const auto& [key, value] : c.method.params->entries()) listed.push_back(key);
    auto keys = room->keys();
    std::sort(keys.begin(), keys.end());
    std::sort(listed.begin(), listed.end());
    EXPECT_EQ(listed, keys);
  }
}

}  // namespace
}  // namespace hybridsph
