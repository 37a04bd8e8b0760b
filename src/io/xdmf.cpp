// XDMF descriptors: text only, written by rank 0, referencing the datasets of the .h5 files.
#include "hybridsph/io/xdmf.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace hybridsph {
namespace {

namespace fs = std::filesystem;

/// The shortest text that reads back as `value` (std::to_chars: fixed or scientific,
/// whichever is shorter).
std::string number(double value) {
  std::array<char, 64> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
  return std::string(text.data(), result.ptr);
}

std::string xml_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A dataset of one group as XDMF sees it.
struct XdmfItem {
  std::string name;
  int ncomp = 1;
  const char* number_type = "Float";
  int precision = 8;
};

std::vector<XdmfItem> xdmf_items(const SnapshotGroup& group) {
  std::vector<XdmfItem> items;
  for (const auto& field : group.fields) items.push_back({field.name, field.ncomp});
  items.push_back({"id", 1, "Int", 8});
  items.push_back({"rank", 1, "Int", 4});
  return items;
}

std::string data_item(const std::string& h5_name, const SnapshotGroup& group,
                      const XdmfItem& item) {
  std::string dims = std::to_string(group.global_count);
  if (item.ncomp > 1) dims += fmt::format(" {}", item.ncomp);
  return fmt::format(
      "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}</DataItem>",
      dims, item.number_type, item.precision,
      xml_escape(h5_name + ":/" + group.name + "/" + item.name));
}

/// One element wrapping one DataItem: `<Tag attributes>` DataItem `</Tag>`.
void write_element(std::ostream& out, const std::string& indent, const std::string& tag,
                   const std::string& attributes, const std::string& item) {
  out << fmt::format("{0}<{1} {2}>\n{0}  {3}\n{0}</{1}>\n", indent, tag, attributes, item);
}

/// One Uniform grid of Polyvertex points referencing the datasets of `group` in `h5_name`
/// (a file name relative to the .xmf). The `id` column (0 .. N-1 in row order) doubles as the
/// connectivity: without it, the Xdmf3 readers make points but no vertex cells.
void write_grid(std::ostream& out, const std::string& h5_name, const SnapshotGroup& group,
                double time, const std::string& indent) {
  const std::string in = indent + "  ";
  out << fmt::format("{}<Grid Name=\"{}\" GridType=\"Uniform\">\n", indent, xml_escape(group.name))
      << fmt::format("{}<Time Value=\"{}\"/>\n", in, number(time));
  const auto items = xdmf_items(group);
  const auto item_named = [&](const std::string& name) {
    return *std::find_if(items.begin(), items.end(),
                         [&](const XdmfItem& item) { return item.name == name; });
  };
  write_element(out, in, "Topology",
                fmt::format("TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" "
                            "NodesPerElement=\"1\"",
                            group.global_count),
                data_item(h5_name, group, item_named("id")));
  write_element(out, in, "Geometry", "GeometryType=\"XYZ\"",
                data_item(h5_name, group, item_named("position")));
  for (const auto& item : items) {
    if (item.name == "position") continue;
    write_element(out, in, "Attribute",
                  fmt::format("Name=\"{}\" AttributeType=\"{}\" Center=\"Node\"",
                              xml_escape(item.name), item.ncomp == 1 ? "Scalar" : "Vector"),
                  data_item(h5_name, group, item));
  }
  out << indent << "</Grid>\n";
}

const char* const kXdmfHeader =
    "<?xml version=\"1.0\" ?>\n"
    "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    "<Xdmf Version=\"2.0\">\n"
    "  <Domain>\n";
const char* const kXdmfFooter =
    "  </Domain>\n"
    "</Xdmf>\n";

const SnapshotGroup* find_group(const std::vector<SnapshotGroup>& groups, const std::string& name) {
  const auto it = std::find_if(groups.begin(), groups.end(),
                               [&](const SnapshotGroup& g) { return g.name == name; });
  return it == groups.end() ? nullptr : &*it;
}

}  // namespace

std::string snapshot_stem(int index) {
  return fmt::format("snapshot_{:05d}", index);
}

void write_text_atomically(const fs::path& file, const std::string& text) {
  fs::path tmp = file;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot rename {}: {}", tmp.string(), ec.message()));
}

std::string snapshot_xdmf(const SnapshotInfo& info, const std::vector<SnapshotGroup>& groups) {
  const std::string h5_name = snapshot_stem(info.index) + ".h5";
  std::ostringstream out;
  out << kXdmfHeader
      << fmt::format("    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n",
                     snapshot_stem(info.index))
      << fmt::format("      <Time Value=\"{}\"/>\n", number(info.time));
  for (const auto& group : groups) write_grid(out, h5_name, group, info.time, "      ");
  out << "    </Grid>\n" << kXdmfFooter;
  return out.str();
}

void write_series(const std::filesystem::path& dir, const std::vector<SnapshotInfo>& snapshots,
                  const std::vector<SnapshotGroup>& groups_of_last) {
  const SnapshotGroup* fluid = find_group(groups_of_last, "fluid");
  if (fluid == nullptr)
    throw std::invalid_argument("write_series: there is no group named 'fluid'");
  if (snapshots.empty()) throw std::invalid_argument("write_series: no snapshots");

  std::ostringstream series;
  series << kXdmfHeader
         << "    <Grid Name=\"fluid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& info : snapshots) {
    SnapshotGroup rows{
        fluid->name, info.fluid_count >= 0 ? info.fluid_count : fluid->global_count, {}, {}};
    for (const auto& field : fluid->fields) rows.fields.push_back({field.name, field.ncomp, {}});
    write_grid(series, snapshot_stem(info.index) + ".h5", rows, info.time, "      ");
  }
  series << "    </Grid>\n" << kXdmfFooter;
  write_text_atomically(dir / "series.xmf", series.str());

  const fs::path walls_file = dir / "walls.xmf";
  if (const SnapshotGroup* wall = find_group(groups_of_last, "wall")) {
    std::ostringstream walls;
    walls << kXdmfHeader;
    write_grid(walls, snapshot_stem(snapshots.back().index) + ".h5", *wall, snapshots.back().time,
               "    ");
    walls << kXdmfFooter;
    write_text_atomically(walls_file, walls.str());
  } else {
    std::error_code ec;
    fs::remove(walls_file, ec);  // a stale one from an earlier run would point at other data
  }
}

}  // namespace hybridsph
