// Test fixtures for the dictionary: small field files with known weights written straight in
// the dnf.shape-field / dnf.motion-field layout, and an independent double-precision forward
// pass of the field computed from weight_v / weight_g by hand (no torch, no dictionary code).
#pragma once
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/io/h5.hpp"

namespace dnf::test {

struct SmallField {
  nlohmann::json network;
  std::vector<std::vector<double>> v, g, bias;  // per layer; g empty for the output layer
  std::vector<int64_t> outs, ins;
  std::vector<std::string> names;
  std::vector<float> codes;        // [I, Ls] or [I, F, Lm]
  std::vector<float> shape_codes;  // motion: [I, Ls]
  int64_t instances = 0, frames = 1;

  int64_t code_total() const {
    int64_t s = 0;
    for (auto d : network["code_dims"]) s += d.get<int64_t>();
    return s;
  }
  int64_t input_dim() const { return code_total() + 3 + 6 * network["frequencies"].get<int64_t>(); }

  // codes: the network's code input ([z_s] or [z_s, z_m]); x: one point.
  std::vector<double> forward(const std::vector<double>& codes, const double* x) const {
    const int64_t F = network["frequencies"];
    std::vector<double> input(codes);
    for (int c = 0; c < 3; ++c) input.push_back(M_PI * x[c]);
    double f = 1;
    for (int64_t i = 0; i < F; ++i, f *= 2) {
      for (int c = 0; c < 3; ++c) input.push_back(std::sin(f * M_PI * x[c]));
      for (int c = 0; c < 3; ++c) input.push_back(std::cos(f * M_PI * x[c]));
    }
    const int64_t depth = network["depth"], skip = network["skip_layer"];
    std::vector<double> h = input;
    for (int64_t l = 0; l <= depth; ++l) {
      if (l == skip) h.insert(h.end(), input.begin(), input.end());
      std::vector<double> y(outs[l]);
      for (int64_t o = 0; o < outs[l]; ++o) {
        double dot = 0, norm = 0;
        for (int64_t i = 0; i < ins[l]; ++i) {
          dot += v[l][o * ins[l] + i] * h[i];
          norm += v[l][o * ins[l] + i] * v[l][o * ins[l] + i];
        }
        y[o] = (g[l].empty() ? dot : g[l][o] * dot / std::sqrt(norm)) + bias[l][o];
        if (l < depth) y[o] = std::max(0.0, y[o]);
      }
      h = y;
    }
    if (network["output"] == "tanh") return {std::tanh(h[0])};
    return {x[0] + h[0], x[1] + h[1], x[2] + h[2]};
  }
};

// kind "shape": code_dims [Ls]; "motion": [Ls, Lm], `frames` frames.
inline SmallField make_small_field(const std::string& kind, int64_t instances, int64_t frames, uint64_t seed,
                                   int64_t width = 32, int64_t ls = 6, int64_t lm = 4, int64_t freqs = 2) {
  SmallField f;
  f.instances = instances;
  f.frames = kind == "motion" ? frames : 1;
  f.network = {{"kind", kind},   {"frequencies", freqs}, {"width", width},        {"depth", 8},
               {"skip_layer", 4}, {"output_dim", kind == "shape" ? 1 : 3},
               {"output", kind == "shape" ? "tanh" : "offset"}, {"weight_norm", true}};
  f.network["code_dims"] = kind == "shape" ? nlohmann::json{ls} : nlohmann::json{ls, lm};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_real_distribution<double> gain(0.6, 1.4);
  const int64_t in_dim = f.input_dim();
  for (int64_t l = 0; l <= 8; ++l) {
    const int64_t in = l == 0 ? in_dim : width;
    const int64_t out = l == 8 ? (kind == "shape" ? 1 : 3) : (l == 3 ? width - in_dim : width);
    f.ins.push_back(in);
    f.outs.push_back(out);
    std::vector<double> v(out * in), b(out), g;
    for (auto& x : v) x = n01(rng);
    for (auto& x : b) x = 0.1 * n01(rng);
    if (l < 8) {
      g.resize(out);
      for (auto& x : g) x = gain(rng);
    } else {
      for (auto& x : v) x *= 0.3 / std::sqrt(double(in));
    }
    f.v.push_back(v);
    f.g.push_back(g);
    f.bias.push_back(b);
  }
  for (int64_t i = 0; i < instances; ++i) f.names.push_back("seq" + std::to_string(i));
  const int64_t lc = kind == "shape" ? ls : lm;
  for (int64_t i = 0; i < instances * f.frames * lc; ++i) f.codes.push_back(float(0.5 * n01(rng)));
  if (kind == "motion")
    for (int64_t i = 0; i < instances * ls; ++i) f.shape_codes.push_back(float(0.5 * n01(rng)));
  // Store exactly what the file will hold (float32), so the reference uses the same numbers.
  for (auto* group : {&f.v, &f.g, &f.bias})
    for (auto& vec : *group)
      for (auto& x : vec) x = double(float(x));
  return f;
}

inline void write_small_field(const SmallField& f, const std::string& path) {
  const std::string kind = f.network["kind"];
  h5::Provenance prov;
  prov.format = "dnf." + kind + "-field";
  prov.producer = "test";
  h5::Writer w(path, prov, true);
  w.set_attr("", "network", f.network.dump());
  for (size_t l = 0; l < f.v.size(); ++l) {
    const std::string g = "network/layer" + std::to_string(l) + "/";
    const std::vector<float> v(f.v[l].begin(), f.v[l].end()), b(f.bias[l].begin(), f.bias[l].end());
    if (f.g[l].empty()) {
      w.write(g + "weight", v.data(), {f.outs[l], f.ins[l]});
    } else {
      const std::vector<float> gg(f.g[l].begin(), f.g[l].end());
      w.write(g + "weight_v", v.data(), {f.outs[l], f.ins[l]});
      w.write(g + "weight_g", gg.data(), {f.outs[l]});
    }
    w.write(g + "bias", b.data(), {f.outs[l]});
  }
  const int64_t ls = f.network["code_dims"][0];
  if (kind == "shape") {
    w.write("codes", f.codes.data(), {f.instances, ls});
  } else {
    const int64_t lm = f.network["code_dims"][1];
    w.write("codes", f.codes.data(), {f.instances, f.frames, lm});
    w.write("shape_codes", f.shape_codes.data(), {f.instances, ls});
  }
  w.write_strings("names", f.names);
  const std::vector<float> loss{1.0f};
  w.write("loss", loss);
  w.commit();
}

}  // namespace dnf::test
