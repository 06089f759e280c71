#include "analysis/cloud/internal/cloud_file_check.h"

#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope::internal {
namespace {

namespace fs = std::filesystem;

std::uint64_t FileSize(const fs::path& file) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file, "", "cannot be read (" + ec.message() + ")");
  return size;
}

// A whole non-negative integer, within `max`.
bool ParseCount(const std::string& s, std::uint64_t max, std::uint64_t* out) {
  if (s.empty() || s.size() > 20) return false;
  std::uint64_t v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
    if (v > (max - static_cast<std::uint64_t>(c - '0')) / 10) return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  *out = v;
  return true;
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

// Reads header lines (up to `stop_word`), each without its line ending; returns the byte
// offset just after the stop line. Throws when the header is missing or too long.
std::uint64_t ReadHeader(std::ifstream& in, const fs::path& file, const std::string& stop_word,
                         std::vector<std::pair<int, std::string>>* lines) {
  std::string line;
  std::uint64_t offset = 0;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    offset += line.size() + 1;
    if (offset > kMaxCloudHeaderBytes) {
      throw InputError(file, number,
                       fmt::format("no {} line in the first {} bytes (not a point "
                                   "cloud header?)",
                                   stop_word, kMaxCloudHeaderBytes));
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines->emplace_back(number, line);
    const auto w = Words(line);
    if (!w.empty() && w[0] == stop_word) return offset;
  }
  throw InputError(file, number, "the header ends without a " + stop_word + " line");
}

// Number of lines after `offset` and whether each of the first `rows` has `tokens` words.
void CheckAsciiRows(std::ifstream& in, const fs::path& file, int first_line, std::uint64_t rows,
                    std::size_t tokens) {
  std::string line;
  std::uint64_t seen = 0;
  while (seen < rows && std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (tokens > 0 && Words(line).size() != tokens) {
      throw InputError(file, first_line + static_cast<int>(seen) + 1,
                       fmt::format("expected {} values on a point's line", tokens));
    }
    ++seen;
  }
  if (seen < rows) {
    throw InputError(file, "",
                     fmt::format("the header promises {} points, the file has {} lines "
                                 "of data",
                                 rows, seen));
  }
}

// A PCD header's keyword lines: keyword -> (line number, its words). PCL's reader misbehaves
// on lines it does not know (a null read on a stray "FIEL" line found by fuzzing): only the
// format's keywords are accepted, each once.
using PcdKeys = std::map<std::string, std::pair<int, std::vector<std::string>>>;

PcdKeys ReadPcdKeys(const fs::path& file, const std::vector<std::pair<int, std::string>>& lines) {
  static const std::set<std::string> kKeywords = {"VERSION", "FIELDS", "SIZE",   "TYPE",
                                                  "COUNT",   "WIDTH",  "HEIGHT", "VIEWPOINT",
                                                  "POINTS",  "DATA"};
  PcdKeys keys;
  for (const auto& [number, line] : lines) {
    const auto w = Words(line);
    if (w.empty() || w[0][0] == '#') continue;
    if (!kKeywords.count(w[0])) {
      throw InputError(
          file, number,
          "expected a PCD header keyword (FIELDS, SIZE, ...), found '" + w[0].substr(0, 40) + "'");
    }
    if (keys.count(w[0])) throw InputError(file, number, w[0] + " given twice in the header");
    keys[w[0]] = {number, std::vector<std::string>(w.begin() + 1, w.end())};
  }
  return keys;
}

const std::vector<std::string>& NeedKey(const PcdKeys& keys, const fs::path& file,
                                        const char* key) {
  const auto it = keys.find(key);
  if (it == keys.end()) throw InputError(file, key, "missing from the PCD header");
  return it->second.second;
}

// The fields' sizes, types and counts checked: bytes and values per point, and whether x, y, z
// are single float fields.
struct PcdLayout {
  std::uint64_t point_bytes = 0, values = 0;
  bool has_xyz = false;
};

PcdLayout ReadPcdLayout(const PcdKeys& keys, const fs::path& file) {
  const std::vector<std::string>& fields = NeedKey(keys, file, "FIELDS");
  const std::size_t n = fields.size();
  if (n == 0 || n > 1024) throw InputError(file, "FIELDS", "expected 1 to 1024 field names");
  auto per_field = [&](const char* key, std::vector<std::string> fallback) {
    const auto it = keys.find(key);
    std::vector<std::string> v = it == keys.end() ? fallback : it->second.second;
    if (v.size() != n) {
      throw InputError(file, key, fmt::format("expected {} entries, one per field", n));
    }
    return v;
  };
  const auto sizes = per_field("SIZE", {});
  const auto types = per_field("TYPE", {});
  const auto counts = per_field("COUNT", std::vector<std::string>(n, "1"));
  PcdLayout layout;
  int xyz = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t sz = 0, c = 0;
    if (!ParseCount(sizes[i], 8, &sz) || (sz != 1 && sz != 2 && sz != 4 && sz != 8)) {
      throw InputError(file, "SIZE", "expected 1, 2, 4 or 8 bytes for field " + fields[i]);
    }
    if (types[i] != "I" && types[i] != "U" && types[i] != "F") {
      throw InputError(file, "TYPE", "expected I, U or F for field " + fields[i]);
    }
    if (types[i] == "F" && sz != 4 && sz != 8) {
      throw InputError(file, "SIZE", "a float field (" + fields[i] + ") has 4 or 8 bytes");
    }
    if (!ParseCount(counts[i], 1'000'000, &c) || c == 0) {
      throw InputError(file, "COUNT", "expected 1 to 1000000 values for field " + fields[i]);
    }
    if ((fields[i] == "x" || fields[i] == "y" || fields[i] == "z") && types[i] == "F" && c == 1) {
      ++xyz;
    }
    layout.point_bytes += sz * c;
    layout.values += c;
  }
  layout.has_xyz = xyz == 3;
  return layout;
}

// WIDTH x HEIGHT within the limit, and POINTS (when given) equal to it.
void ReadPcdSize(PcdKeys& keys, const fs::path& file, CloudHeader& h) {
  if (!ParseCount(NeedKey(keys, file, "WIDTH").empty() ? "" : NeedKey(keys, file, "WIDTH")[0],
                  kMaxCloudPoints, &h.width) ||
      !ParseCount(
          keys.count("HEIGHT") && !keys["HEIGHT"].second.empty() ? keys["HEIGHT"].second[0] : "1",
          kMaxCloudPoints, &h.height)) {
    throw InputError(file, "WIDTH",
                     fmt::format("expected WIDTH and HEIGHT from 0 to {}", kMaxCloudPoints));
  }
  h.points = h.width * h.height;
  if (h.points > kMaxCloudPoints) {
    throw InputError(file, "WIDTH",
                     fmt::format("{} x {} points is more than the {} allowed", h.width, h.height,
                                 kMaxCloudPoints));
  }
  if (keys.count("POINTS")) {
    std::uint64_t points = 0;
    if (keys["POINTS"].second.empty() ||
        !ParseCount(keys["POINTS"].second[0], kMaxCloudPoints, &points) || points != h.points) {
      throw InputError(file, "POINTS", fmt::format("expected WIDTH x HEIGHT = {}", h.points));
    }
  }
}

// binary_compressed: the two size words after the header match the points and the file.
void CheckCompressedPcd(std::ifstream& in, const fs::path& file, std::uint64_t data_offset,
                        std::uint64_t available, std::uint64_t points, std::uint64_t point_bytes) {
  std::uint32_t sizes_le[2] = {0, 0};
  in.clear();
  in.seekg(static_cast<std::streamoff>(data_offset));
  in.read(reinterpret_cast<char*>(sizes_le), sizeof sizes_le);
  if (in.gcount() != sizeof sizes_le) {
    throw InputError(file, "DATA", "binary_compressed data without its two size words");
  }
  if (sizes_le[1] != points * point_bytes) {
    throw InputError(file, "DATA",
                     fmt::format("compressed data expands to {} bytes; {} points x {} bytes "
                                 "are {}",
                                 sizes_le[1], points, point_bytes, points * point_bytes));
  }
  if (available < 8 + static_cast<std::uint64_t>(sizes_le[0])) {
    throw InputError(file, "DATA",
                     fmt::format("{} compressed bytes announced, {} in the file", sizes_le[0],
                                 available < 8 ? 0 : available - 8));
  }
}

}  // namespace

CloudHeader CheckPcdFile(const fs::path& file) {
  const std::uint64_t size = FileSize(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot be read");
  std::vector<std::pair<int, std::string>> lines;
  const std::uint64_t data_offset = ReadHeader(in, file, "DATA", &lines);
  PcdKeys keys = ReadPcdKeys(file, lines);
  const PcdLayout layout = ReadPcdLayout(keys, file);
  CloudHeader h;
  h.has_xyz = layout.has_xyz;
  if (!h.has_xyz) throw InputError(file, "FIELDS", "expected float fields x, y and z");
  ReadPcdSize(keys, file, h);
  const std::vector<std::string>& data = NeedKey(keys, file, "DATA");
  const std::string kind = data.empty() ? "" : data[0];
  const std::uint64_t available = size - std::min(size, data_offset);
  if (kind == "ascii") {
    CheckAsciiRows(in, file, keys["DATA"].first, h.points, static_cast<std::size_t>(layout.values));
  } else if (kind == "binary") {
    if (available < h.points * layout.point_bytes) {
      throw InputError(
          file, "DATA",
          fmt::format("binary data of {} points x {} bytes needs {} bytes, the "
                      "file has {} after the header",
                      h.points, layout.point_bytes, h.points * layout.point_bytes, available));
    }
  } else if (kind == "binary_compressed") {
    CheckCompressedPcd(in, file, data_offset, available, h.points, layout.point_bytes);
  } else {
    throw InputError(file, "DATA", "expected ascii, binary or binary_compressed");
  }
  return h;
}

namespace {

// A PLY element: its name, count, least bytes per item (lists counted as empty), properties.
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t min_bytes = 0;
  std::vector<std::string> properties;
};

// The PLY header's format and elements; InputError naming the line of anything else.
std::vector<PlyElement> ReadPlyElements(const fs::path& file,
                                        const std::vector<std::pair<int, std::string>>& lines,
                                        std::string& format) {
  static const std::map<std::string, int> kTypes = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  std::vector<PlyElement> elements;
  for (const auto& [number, line] : lines) {
    const auto w = Words(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || w[0] == "end_header") continue;
    if (w[0] == "format") {
      if (w.size() < 2 ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
        throw InputError(file, number,
                         "expected format ascii, binary_little_endian or binary_big_endian");
      }
      format = w[1];
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !ParseCount(w[2], 4 * kMaxCloudPoints, &e.count)) {
        throw InputError(
            file, number,
            fmt::format("expected 'element NAME COUNT' with COUNT up to {}", 4 * kMaxCloudPoints));
      }
      e.name = w[1];
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) throw InputError(file, number, "a property before any element");
      PlyElement& e = elements.back();
      if (w.size() == 5 && w[1] == "list" && kTypes.count(w[2]) && kTypes.count(w[3])) {
        e.min_bytes += static_cast<std::uint64_t>(kTypes.at(w[2]));
        e.properties.push_back(w[4]);
      } else if (w.size() == 3 && kTypes.count(w[1])) {
        e.min_bytes += static_cast<std::uint64_t>(kTypes.at(w[1]));
        e.properties.push_back(w[2]);
      } else {
        throw InputError(file, number, "expected 'property TYPE NAME' or 'property list ...'");
      }
    } else {
      throw InputError(file, number, "unknown header line '" + w[0] + "'");
    }
  }
  return elements;
}

}  // namespace

CloudHeader CheckPlyFile(const fs::path& file) {
  const std::uint64_t size = FileSize(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot be read");
  std::string first;
  std::getline(in, first);
  const std::uint64_t first_bytes = first.size() + 1;
  if (!first.empty() && first.back() == '\r') first.pop_back();
  if (first != "ply") throw InputError(file, 1, "expected 'ply' (not a PLY file)");
  std::vector<std::pair<int, std::string>> lines;
  const std::uint64_t data_offset = first_bytes + ReadHeader(in, file, "end_header", &lines);
  std::string format;
  const std::vector<PlyElement> elements = ReadPlyElements(file, lines, format);
  if (format.empty()) throw InputError(file, "format", "missing from the PLY header");
  CloudHeader h;
  std::uint64_t rows = 0, bytes = 0;
  for (const PlyElement& e : elements) {
    rows += e.count;
    bytes += e.count * e.min_bytes;
    if (e.name == "vertex") {
      h.points = e.count;
      int xyz = 0;
      for (const std::string& p : e.properties) xyz += p == "x" || p == "y" || p == "z";
      h.has_xyz = xyz == 3;
    }
  }
  if (!h.has_xyz) throw InputError(file, "element vertex", "expected vertex properties x, y, z");
  if (h.points > kMaxCloudPoints) {
    throw InputError(
        file, "element vertex",
        fmt::format("{} vertices is more than the {} allowed", h.points, kMaxCloudPoints));
  }
  h.width = h.points;
  h.height = 1;
  const std::uint64_t available = size - std::min(size, data_offset);
  if (format == "ascii") {
    CheckAsciiRows(in, file, static_cast<int>(lines.size()) + 1, rows, 0);
  } else if (available < bytes) {
    throw InputError(file, "element",
                     fmt::format("the elements need at least {} bytes, the file has {} after the "
                                 "header",
                                 bytes, available));
  }
  return h;
}

}  // namespace tubescope::internal
