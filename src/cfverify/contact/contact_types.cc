#include "cfverify/contact/contact_types.h"

#include <algorithm>
#include <charconv>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify::contact {
namespace {

struct PcTypeEntry {
  PcType type;
  std::string_view name;
  bool degenerate;
  int constraints;  // PcConstraints()
};

// One row per type: the table the names, parsing, degeneracy and constraint counts read from.
constexpr PcTypeEntry kPcTypes[] = {
    {PcType::kFaceFace, "face-face", false, 3},
    {PcType::kFaceEdge, "face-edge", false, 2},
    {PcType::kEdgeFace, "edge-face", false, 2},
    {PcType::kFaceVertex, "face-vertex", false, 1},
    {PcType::kVertexFace, "vertex-face", false, 1},
    {PcType::kEdgeEdgeCross, "edge-edge", false, 1},
    {PcType::kEdgeEdgeParallel, "edge-edge-parallel", true, 2},
    {PcType::kEdgeVertex, "edge-vertex", true, 1},
    {PcType::kVertexEdge, "vertex-edge", true, 1},
    {PcType::kVertexVertex, "vertex-vertex", true, 1},
};
static_assert(std::size(kPcTypes) == static_cast<size_t>(PcType::kVertexVertex) + 1);

}  // namespace

std::string ElementRef::Name() const {
  const char prefix = kind == ElementKind::kFace ? 'f' : kind == ElementKind::kEdge ? 'e' : 'v';
  return prefix + std::to_string(index);
}

ElementRef ParseElementRef(std::string_view name) {
  ElementRef ref;
  if (name.size() >= 2) {
    switch (name[0]) {
      case 'f':
        ref.kind = ElementKind::kFace;
        break;
      case 'e':
        ref.kind = ElementKind::kEdge;
        break;
      case 'v':
        ref.kind = ElementKind::kVertex;
        break;
      default:
        ref.index = -2;
    }
    if (ref.index != -2) {
      int value = -1;
      const auto [end, ec] = std::from_chars(name.data() + 1, name.data() + name.size(), value);
      if (ec == std::errc() && end == name.data() + name.size() && value >= 0) {
        ref.index = value;
        return ref;
      }
    }
  }
  throw Error(ErrorCode::kInvalidArgument,
              StrCat("'", name, "' is not an element name; expected fN, eN or vN"));
}

std::string_view PcTypeName(PcType type) { return kPcTypes[static_cast<int>(type)].name; }

bool IsDegenerate(PcType type) { return kPcTypes[static_cast<int>(type)].degenerate; }

int PcConstraints(PcType type) { return kPcTypes[static_cast<int>(type)].constraints; }

PcType ParsePcType(std::string_view name) {
  for (const PcTypeEntry& e : kPcTypes) {
    if (e.name == name) return e.type;
  }
  throw Error(ErrorCode::kInvalidArgument, StrCat("'", name, "' is not a principal contact type"));
}

PcType PcTypeOf(ElementKind a, ElementKind b, bool parallel_edges) {
  using K = ElementKind;
  // Indexed [kind of A's element][kind of B's element].
  static constexpr PcType kTable[3][3] = {
      {PcType::kVertexVertex, PcType::kVertexEdge, PcType::kVertexFace},
      {PcType::kEdgeVertex, PcType::kEdgeEdgeCross, PcType::kEdgeFace},
      {PcType::kFaceVertex, PcType::kFaceEdge, PcType::kFaceFace},
  };
  if (a == K::kEdge && b == K::kEdge && parallel_edges) return PcType::kEdgeEdgeParallel;
  return kTable[static_cast<int>(a)][static_cast<int>(b)];
}

void ContactFormation::Canonicalize() {
  std::sort(pcs.begin(), pcs.end(),
            [](const PrincipalContact& x, const PrincipalContact& y) { return x.Key() < y.Key(); });
  pcs.erase(std::unique(pcs.begin(), pcs.end(),
                        [](const PrincipalContact& x, const PrincipalContact& y) {
                          return x.Key() == y.Key();
                        }),
            pcs.end());
}

std::string ContactFormation::ToString() const {
  std::string out = "{";
  for (size_t i = 0; i < pcs.size(); ++i) {
    if (i) out += ' ';
    out += StrCat(PcTypeName(pcs[i].type), "(", pcs[i].a.Name(), ",", pcs[i].b.Name(), ")");
  }
  return out + "}";
}

ContactFormation ParseContactFormation(std::string_view text) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == ','; };
  const auto trim = [&](std::string_view t) {
    while (!t.empty() && is_space(t.front())) t.remove_prefix(1);
    while (!t.empty() && is_space(t.back())) t.remove_suffix(1);
    return t;
  };
  std::string_view rest = trim(text);
  if (!rest.empty() && rest.front() == '{') {
    if (rest.back() != '}') {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("contact formation '", text, "': a '{' without its closing '}'"));
    }
    rest = trim(rest.substr(1, rest.size() - 2));
  }
  ContactFormation cf;
  // Each PC reads TYPE(A_ELEMENT,B_ELEMENT).
  while (!rest.empty()) {
    const size_t open = rest.find('(');
    const size_t close = rest.find(')');
    if (open == std::string_view::npos || close == std::string_view::npos || close < open) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("contact formation '", text, "': '", rest,
                         "' is not a principal contact TYPE(A_ELEMENT,B_ELEMENT)"));
    }
    const std::string_view pc_text = rest.substr(0, close + 1);
    const std::string_view inside = rest.substr(open + 1, close - open - 1);
    const size_t comma = inside.find(',');
    if (comma == std::string_view::npos) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("contact formation '", text, "': '", pc_text,
                         "' needs two elements, A's and B's, separated by a comma"));
    }
    PrincipalContact pc;
    pc.type = ParsePcType(trim(rest.substr(0, open)));
    pc.a = ParseElementRef(trim(inside.substr(0, comma)));
    pc.b = ParseElementRef(trim(inside.substr(comma + 1)));
    const bool parallel = pc.type == PcType::kEdgeEdgeParallel;
    if (PcTypeOf(pc.a.kind, pc.b.kind, parallel) != pc.type) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("contact formation '", text, "': '", pc_text, "': a ", PcTypeName(pc.type),
                         " contact cannot join ", pc.a.Name(), " and ", pc.b.Name()));
    }
    cf.pcs.push_back(pc);
    rest = trim(rest.substr(close + 1));
  }
  cf.Canonicalize();
  return cf;
}

std::string_view EcTypeName(EcType type) {
  switch (type) {
    case EcType::kVertexFace:
      return "vertex-face";
    case EcType::kFaceVertex:
      return "face-vertex";
    case EcType::kEdgeEdge:
      return "edge-edge";
  }
  return "edge-edge";
}

}  // namespace cfverify::contact
