// Checks that an OFF or PLY file (by name or by content) holds what its header promises
// before Assimp reads it.
// Assimp's OFF reader skips faces whose indices are out of range and its PLY reader accepts
// files cut short (a truncated binary PLY made it read past the end), so a broken mesh came
// out as a different, silently wrong one. Only the counts and indices are checked here;
// reading the geometry stays Assimp's.
#include "scene/mesh_check.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "fss/error.h"

namespace fss {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

[[noreturn]] void bad(const std::filesystem::path& file, const std::string& what) {
  throw InputError(fmt::format("{}: cannot read mesh: {}", file.string(), what));
}

// Reads the next whitespace-separated token that is not in a '#' comment (OFF allows them).
bool next_token(std::istream& in, std::string& tok) {
  while (in >> tok) {
    if (tok[0] != '#') return true;
    std::string rest;
    std::getline(in, rest);
  }
  return false;
}

bool parse_count(const std::string& tok, std::uint64_t& value) {
  if (tok.empty() || tok.size() > 12 || !std::all_of(tok.begin(), tok.end(), ::isdigit)) return false;
  value = std::stoull(tok);
  return true;
}

void check_off(const std::filesystem::path& file, std::istream& in) {
  std::string tok;
  if (!next_token(in, tok)) bad(file, "empty OFF file");
  // "OFF", or the variants with per-vertex colours, normals, texture coordinates ("COFF",
  // "NOFF", "STOFF", ...); the counts may follow on the same line.
  const std::string head = lower(tok);
  if (head.size() < 3 || head.substr(head.size() - 3) != "off") bad(file, "expected an OFF header");
  // Plain OFF: three numbers a vertex, however they are laid out; the variants add values to
  // each vertex line, which is then read line by line.
  const bool plain = head == "off";
  std::uint64_t nv = 0, nf = 0, ne = 0;
  std::string a, b, c;
  if (!next_token(in, a) || !next_token(in, b) || !next_token(in, c) || !parse_count(a, nv) ||
      !parse_count(b, nf) || !parse_count(c, ne))
    bad(file, "expected the OFF counts 'vertices faces edges' after the header");
  std::string line;
  std::getline(in, line);
  std::uint64_t seen_v = 0;
  if (plain) {
    for (; seen_v < nv; ++seen_v) {
      std::string x, y, z;
      if (!next_token(in, x) || !next_token(in, y) || !next_token(in, z)) break;
    }
    std::getline(in, line);
  }
  while (seen_v < nv && std::getline(in, line)) {
    std::istringstream ls(line);
    double x, y, z;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#')
      continue;
    if (!(ls >> x >> y >> z)) bad(file, fmt::format("vertex {} of {}: expected three numbers", seen_v, nv));
    ++seen_v;
  }
  if (seen_v < nv) bad(file, fmt::format("the header declares {} vertices, the file holds {}", nv, seen_v));
  std::uint64_t seen_f = 0;
  while (seen_f < nf && std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    std::uint64_t k = 0;
    if (!(ls >> k) || k < 3)
      bad(file, fmt::format("face {}: expected a vertex count of 3 or more", seen_f));
    for (std::uint64_t j = 0; j < k; ++j) {
      long long idx;
      if (!(ls >> idx)) bad(file, fmt::format("face {}: expected {} vertex indices", seen_f, k));
      if (idx < 0 || static_cast<std::uint64_t>(idx) >= nv)
        bad(file, fmt::format("face {}: vertex index {} is out of range (the file has {} vertices)",
                              seen_f, idx, nv));
    }
    ++seen_f;
  }
  if (seen_f < nf) bad(file, fmt::format("the header declares {} faces, the file holds {}", nf, seen_f));
}

struct PlyProperty {
  std::string name;
  bool list = false;
  std::string count_type, type;  // list: count and item types; scalar: type
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

int ply_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

void check_ply(const std::filesystem::path& file, std::istream& in) {
  std::string line;
  if (!std::getline(in, line) || lower(line).rfind("ply", 0) != 0) bad(file, "expected a PLY header");
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      ls >> format;
    } else if (word == "element") {
      PlyElement e;
      std::string n;
      ls >> e.name >> n;
      if (!parse_count(n, e.count)) bad(file, fmt::format("element {}: expected a count, got '{}'", e.name, n));
      // Two elements of one name confused Assimp's PLY reader into an assertion (a fuzz find).
      for (const auto& other : elements)
        if (other.name == e.name) bad(file, fmt::format("element {} is declared twice", e.name));
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) bad(file, "a property before any element");
      PlyProperty p;
      std::string t;
      ls >> t;
      if (t == "list") {
        p.list = true;
        ls >> p.count_type >> p.type >> p.name;
        if (!ply_size(p.count_type) || !ply_size(p.type))
          bad(file, fmt::format("property {}: unknown list types '{} {}'", p.name, p.count_type, p.type));
      } else {
        p.type = t;
        ls >> p.name;
        if (!ply_size(p.type)) bad(file, fmt::format("property {}: unknown type '{}'", p.name, p.type));
      }
      elements.back().props.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
    }
  }
  if (!ended) bad(file, "the PLY header has no end_header");
  std::uint64_t nv = 0;
  for (const auto& e : elements)
    if (e.name == "vertex") nv = e.count;
  if (format == "ascii") {
    for (const auto& e : elements) {
      const bool face = e.name == "face";
      for (std::uint64_t r = 0; r < e.count; ++r) {
        if (!std::getline(in, line))
          bad(file, fmt::format("the header declares {} {} elements, the file holds {}", e.count, e.name, r));
        std::istringstream ls(line);
        for (const auto& p : e.props) {
          if (!p.list) {
            double v;
            if (!(ls >> v)) bad(file, fmt::format("{} {}: expected a value of {}", e.name, r, p.name));
            continue;
          }
          long long k;
          if (!(ls >> k) || k < 0) bad(file, fmt::format("{} {}: expected the length of {}", e.name, r, p.name));
          if (face && k < 3) bad(file, fmt::format("face {}: expected 3 or more vertex indices, got {}", r, k));
          for (long long j = 0; j < k; ++j) {
            double idx;
            if (!(ls >> idx)) bad(file, fmt::format("{} {}: expected {} items of {}", e.name, r, k, p.name));
            if (face && (idx < 0 || idx >= static_cast<double>(nv)))
              bad(file, fmt::format("face {}: vertex index {} is out of range (the file has {} vertices)",
                                    r, static_cast<long long>(idx), nv));
          }
        }
      }
    }
    return;
  }
  if (format != "binary_little_endian" && format != "binary_big_endian")
    bad(file, fmt::format("unknown PLY format '{}'", format));
  // Binary: every row is walked as the header lays it out, so the bytes must hold exactly the
  // declared elements, and each face list must have 3 or more indices in range (a face of 0
  // or 1 indices made Assimp's post-processing abort, docs/reliability.md).
  const bool big = format == "binary_big_endian";
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint64_t at = 0;
  // A scalar type as read here: its size and whether it is a float, a double, or a signed or
  // unsigned integer. Resolved once per property, not per value (bench models have 1.26M faces).
  struct Scalar {
    int size;
    char kind;  // 'f', 'd', 's', 'u'
  };
  auto scalar = [](const std::string& t) {
    const int n = ply_size(t);
    if (t == "float" || t == "float32") return Scalar{n, 'f'};
    if (t == "double" || t == "float64") return Scalar{n, 'd'};
    const bool is_signed = t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
    return Scalar{n, is_signed ? 's' : 'u'};
  };
  auto skip = [&](std::uint64_t bytes, const std::string& what, std::uint64_t row) {
    if (data.size() - at < bytes) bad(file, fmt::format("{} {}: the file ends inside it (cut short?)", what, row));
    at += bytes;
  };
  auto value = [&](Scalar type, const std::string& what, std::uint64_t row) -> double {
    const int n = type.size;
    if (data.size() - at < static_cast<std::uint64_t>(n))
      bad(file, fmt::format("{} {}: the file ends inside it (cut short?)", what, row));
    unsigned char b[8];
    for (int i = 0; i < n; ++i) b[i] = static_cast<unsigned char>(data[at + (big ? n - 1 - i : i)]);
    at += static_cast<std::uint64_t>(n);
    if (type.kind == 'f') {
      float f;
      std::memcpy(&f, b, 4);
      return f;
    }
    if (type.kind == 'd') {
      double d;
      std::memcpy(&d, b, 8);
      return d;
    }
    std::uint64_t u = 0;  // integers are at most 4 bytes (ply_size)
    for (int i = n - 1; i >= 0; --i) u = (u << 8) | b[i];
    if (type.kind == 's' && (u >> (8 * n - 1)) & 1u)
      return static_cast<double>(static_cast<std::int64_t>(u) - (std::int64_t{1} << (8 * n)));
    return static_cast<double>(u);
  };
  for (const auto& e : elements) {
    const bool face = e.name == "face";
    std::vector<std::pair<Scalar, Scalar>> types;  // per property: list length, item (or value)
    for (const auto& p : e.props) types.emplace_back(scalar(p.list ? p.count_type : p.type), scalar(p.type));
    for (std::uint64_t r = 0; r < e.count; ++r) {
      if (at == data.size())
        bad(file, fmt::format("the header declares {} {} elements, the file holds {} (cut short?)", e.count, e.name, r));
      for (std::size_t q = 0; q < e.props.size(); ++q) {
        const auto& p = e.props[q];
        const auto& [length_type, item_type] = types[q];
        if (!p.list) {
          skip(static_cast<std::uint64_t>(item_type.size), e.name, r);
          continue;
        }
        const double k = value(length_type, e.name, r);
        if (!(k >= 0)) bad(file, fmt::format("{} {}: a negative length of {}", e.name, r, p.name));
        if (face && k < 3) bad(file, fmt::format("face {}: expected 3 or more vertex indices, got {}", r, k));
        if (!face) {
          skip(static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(item_type.size), e.name, r);
          continue;
        }
        for (std::uint64_t j = 0; j < static_cast<std::uint64_t>(k); ++j) {
          const double idx = value(item_type, e.name, r);
          if (!(idx >= 0 && idx < static_cast<double>(nv)))
            bad(file, fmt::format("face {}: vertex index {} is out of range (the file has {} vertices)", r, idx, nv));
        }
      }
    }
  }
  // Some writers end the file with a newline; anything else there means the header is wrong.
  const bool blank_tail = std::all_of(data.begin() + static_cast<std::ptrdiff_t>(at), data.end(),
                                      [](char c) { return c == '\n' || c == '\r' || c == ' '; });
  if (!blank_tail)
    bad(file, fmt::format("{} bytes after the last declared element; expected the file to end there",
                          data.size() - at));
}

}  // namespace

void check_mesh_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return;  // Assimp reports a missing file in its own words
  // Assimp picks a reader by the content as well as the name (a PLY named .gltf went to its
  // PLY reader and crashed it, a fuzz find), so the check goes by both.
  char head[8] = {};
  in.read(head, sizeof head);
  const std::streamsize got = in.gcount();
  in.clear();
  in.seekg(0);
  std::string first(head, static_cast<std::size_t>(got > 0 ? got : 0));
  first = lower(first.substr(0, first.find_first_of(" \t\r\n")));
  const std::string ext = lower(file.extension().string());
  const bool ply = ext == ".ply" || first == "ply";
  const bool off = !ply && (ext == ".off" || (first.size() >= 3 && first.size() <= 5 &&
                                              first.substr(first.size() - 3) == "off"));
  if (ply)
    check_ply(file, in);
  else if (off)
    check_off(file, in);
}

}  // namespace fss
