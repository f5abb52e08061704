#include "obj_reader.hpp"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace landmesh::eval {
namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// A cursor over one line.
struct Line {
  const char* p;
  const char* end;

  void skipSpace() {
    while (p < end && isSpace(*p)) ++p;
  }
  bool atEnd() {
    skipSpace();
    return p >= end;
  }
  std::string_view word() {
    skipSpace();
    const char* b = p;
    while (p < end && !isSpace(*p)) ++p;
    return {b, static_cast<size_t>(p - b)};
  }
  bool number(double* v) {
    skipSpace();
    if (p < end && *p == '+') ++p;  // from_chars rejects a leading '+'
    auto r = std::from_chars(p, end, *v);
    if (r.ec != std::errc() || (r.ptr < end && !isSpace(*r.ptr))) return false;
    p = r.ptr;
    return true;
  }
  std::string rest() {
    skipSpace();
    const char* e = end;
    while (e > p && isSpace(e[-1])) --e;
    return {p, static_cast<size_t>(e - p)};
  }
};

// Resolves a 1-based or negative OBJ index against `count` elements.
bool resolveIndex(std::string_view s, size_t count, int64_t* out) {
  int64_t i = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), i);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || i == 0) return false;
  int64_t k = i > 0 ? i - 1 : static_cast<int64_t>(count) + i;
  if (k < 0 || k >= static_cast<int64_t>(count)) return false;
  *out = k;
  return true;
}

}  // namespace

Status readWholeFile(const std::string& path, std::string* text) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::badInput(path + ": cannot open");
  text->clear();
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text->append(buf, n);
  bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) return Status::badInput(path + ": read error");
  return Status::ok();
}

Status parseObj(const std::string& text, const std::string& name, ObjMesh* out) {
  *out = ObjMesh{};
  const char* p = text.data();
  const char* end = p + text.size();
  int64_t lineNo = 0;
  std::vector<std::pair<int64_t, int64_t>> corners;
  while (p < end) {
    const char* e = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!e) e = end;
    Line line{p, e};
    p = e + 1;
    ++lineNo;
    auto bad = [&](const std::string& what) {
      return Status::badInput(name + ":" + std::to_string(lineNo) + ": " + what);
    };
    if (line.atEnd()) continue;
    if (*line.p == '#') {
      ++line.p;
      if (line.word() == "origin") {
        std::array<double, 3> o{};
        if (line.number(&o[0]) && line.number(&o[1]) && line.number(&o[2])) out->origin = o;
      }
      continue;
    }
    std::string_view tag = line.word();
    if (tag == "v") {
      Vec3 v;
      if (!line.number(&v.x) || !line.number(&v.y) || !line.number(&v.z)) return bad("malformed vertex");
      // Normalise -0 so that welding by value treats it like +0.
      v.x += 0.0, v.y += 0.0, v.z += 0.0;
      out->positions.push_back(v);
    } else if (tag == "vt") {
      std::array<double, 2> t{};
      if (!line.number(&t[0]) || !line.number(&t[1])) return bad("malformed texture coordinate");
      out->uvs.push_back(t);
    } else if (tag == "f") {
      corners.clear();
      while (!line.atEnd()) {
        std::string_view c = line.word();
        size_t s1 = c.find('/');
        std::string_view vs = c.substr(0, s1);
        int64_t vi = 0, ti = -1;
        if (!resolveIndex(vs, out->positions.size(), &vi)) return bad("bad vertex index '" + std::string(c) + "'");
        if (s1 != std::string_view::npos) {
          std::string_view rest = c.substr(s1 + 1);
          std::string_view ts = rest.substr(0, rest.find('/'));
          if (!ts.empty() && !resolveIndex(ts, out->uvs.size(), &ti))
            return bad("bad texture index '" + std::string(c) + "'");
        }
        corners.emplace_back(vi, ti);
      }
      if (corners.size() < 3) return bad("face with fewer than 3 corners");
      for (size_t k = 1; k + 1 < corners.size(); ++k) {
        ObjFace f;
        const std::pair<int64_t, int64_t>* cs[3] = {&corners[0], &corners[k], &corners[k + 1]};
        for (int j = 0; j < 3; ++j) {
          f.v[j] = static_cast<uint32_t>(cs[j]->first);
          f.vt[j] = static_cast<int32_t>(cs[j]->second);
        }
        out->faces.push_back(f);
      }
    } else if (tag == "mtllib") {
      out->mtllib = line.rest();
    }
  }
  return Status::ok();
}

Status readObj(const std::string& path, ObjMesh* out) {
  std::string text;
  LANDMESH_RETURN_IF_ERROR(readWholeFile(path, &text));
  return parseObj(text, path, out);
}

Status readMtlTexture(const std::string& path, std::string* texture) {
  std::string text;
  LANDMESH_RETURN_IF_ERROR(readWholeFile(path, &text));
  texture->clear();
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    const char* e = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!e) e = end;
    Line line{p, e};
    p = e + 1;
    if (line.word() == "map_Kd") {
      *texture = line.rest();
      return Status::ok();
    }
  }
  return Status::ok();
}

}  // namespace landmesh::eval
