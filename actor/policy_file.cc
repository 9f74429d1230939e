#include "actor/policy_file.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "common/atomic_file.h"
#include "common/crc32.h"

namespace dfc::actor {
namespace {

constexpr std::size_t kHeaderBytes = 20;

std::string JoinInts(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

template <typename T>
void Put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

template <typename T>
T Get(const std::string& in, std::size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
}

StatusOr<long long> Integer(const std::map<std::string, std::string>& h, const std::string& key) {
  auto it = h.find(key);
  if (it == h.end()) return Status::Error("header has no " + key);
  try {
    std::size_t used = 0;
    const long long v = std::stoll(it->second, &used);
    if (used != it->second.size()) throw std::invalid_argument(key);
    return v;
  } catch (const std::exception&) {
    return Status::Error("header " + key + " = '" + it->second + "' is not an integer");
  }
}

}  // namespace

Status WritePolicyFile(const std::string& path, const PolicyFile& f) {
  std::ostringstream header;
  header << "kind: " << PolicyKindName(f.kind) << "\n"
         << "obs_dim: " << f.obs_dim << "\n"
         << "action_dim: " << f.action_dim << "\n"
         << "hidden: " << JoinInts(f.hidden) << "\n"
         << "layer_norm: " << (f.layer_norm ? 1 : 0) << "\n"
         << "weights: " << f.weights.size() << "\n"
         << "env: " << f.env << "\n"
         << "source: " << f.source << "\n"
         << "step: " << f.step << "\n\n";
  std::string payload = header.str();
  payload.append(reinterpret_cast<const char*>(f.weights.data()), f.weights.size() * sizeof(float));
  std::string out(kPolicyFileMagic, 8);
  Put<std::uint64_t>(out, payload.size());
  Put<std::uint32_t>(out, Crc32(payload.data(), payload.size()));
  out += payload;
  return WriteFileAtomically(path, out);
}

StatusOr<PolicyFile> ReadPolicyFile(const std::string& path) {
  auto fail = [&](const std::string& why) {
    return Status::Error("policy file " + path + ": " + why);
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open it (does it exist?)");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderBytes || bytes.compare(0, 8, kPolicyFileMagic, 8) != 0) {
    return fail("not a dfc policy file (no DFCPOL01 magic); write one with `dfc export-policy`");
  }
  const auto length = Get<std::uint64_t>(bytes, 8);
  if (bytes.size() - kHeaderBytes != length) {
    return fail("truncated or padded: the header says " + std::to_string(length) +
                " payload bytes, the file has " + std::to_string(bytes.size() - kHeaderBytes));
  }
  const std::string payload = bytes.substr(kHeaderBytes);
  if (Crc32(payload.data(), payload.size()) != Get<std::uint32_t>(bytes, 16)) {
    return fail("CRC mismatch: the file is damaged; export it again");
  }
  const std::size_t end = payload.find("\n\n");
  if (end == std::string::npos) return fail("its text header has no end (empty line)");
  std::map<std::string, std::string> h;
  std::istringstream lines(payload.substr(0, end + 1));
  for (std::string line; std::getline(lines, line);) {
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) {
      if (!line.empty() && line.back() == ':') h[line.substr(0, line.size() - 1)] = "";
      continue;
    }
    h[line.substr(0, colon)] = line.substr(colon + 2);
  }
  PolicyFile f;
  if (h["kind"] == "gaussian") {
    f.kind = PolicyKind::kGaussian;
  } else if (h["kind"] != "one-step") {
    return fail("unknown kind '" + h["kind"] + "' (this dfc knows one-step and gaussian)");
  }
  for (auto [key, out] :
       {std::pair<const char*, int*>{"obs_dim", &f.obs_dim}, {"action_dim", &f.action_dim}}) {
    auto v = Integer(h, key);
    if (!v.ok()) return fail(v.status().message());
    if (*v <= 0) return fail(std::string(key) + " must be positive");
    *out = static_cast<int>(*v);
  }
  std::istringstream widths(h["hidden"]);
  for (std::string w; std::getline(widths, w, ',');) {
    try {
      f.hidden.push_back(std::stoi(w));
    } catch (const std::exception&) {
      return fail("header hidden = '" + h["hidden"] + "' is not a list of widths");
    }
  }
  if (f.hidden.size() > 64) return fail("more than 64 hidden layers: not a dfc network");
  for (int w : f.hidden) {
    if (w <= 0 || w > 65536) return fail("hidden width " + std::to_string(w) + " is out of range");
  }
  f.layer_norm = h["layer_norm"] == "1";
  f.env = h["env"];
  f.source = h["source"];
  auto step = Integer(h, "step");
  if (step.ok()) f.step = *step;
  auto count = Integer(h, "weights");
  if (!count.ok()) return fail(count.status().message());
  const std::size_t body = payload.size() - (end + 2);
  if (*count < 0 || body != static_cast<std::size_t>(*count) * sizeof(float)) {
    return fail("the header says " + std::to_string(*count) + " weights, the file holds " +
                std::to_string(body) + " bytes of them");
  }
  f.weights.resize(static_cast<std::size_t>(*count));
  std::memcpy(f.weights.data(), payload.data() + end + 2, body);
  return f;
}

StatusOr<std::unique_ptr<LearnedPolicy>> MakePolicy(const PolicyFile& f) {
  std::unique_ptr<LearnedPolicy> policy =
      MakeLearnedPolicy(f.kind, f.obs_dim, f.action_dim, f.hidden, f.layer_norm);
  DFC_RETURN_IF_ERROR_CTX(policy->SetWeights(f.weights.data(), f.weights.size()),
                          "policy file for " + f.env);
  return policy;
}

}  // namespace dfc::actor
