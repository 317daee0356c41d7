// Normalisation and frame selection shared by mesh-sample and sdf-bake (docs/formats.md, training samples).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/formats/normalization.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

// normalised = (input - translation) * scale (formats/normalization.hpp). From frame 0: subtract
// the vertex mean, centre the bounding box, scale the longest side to `extent` (1.8, so frame 0
// fits in [-0.9, 0.9]^3).
using formats::Normalization;

inline constexpr double kNormalizedExtent = 1.8;

// Throws InputError (naming `where`) when frame 0 is degenerate (all vertices in one point).
Normalization compute_normalization(const MeshSequence& seq, const std::string& where,
                                    double extent = kNormalizedExtent);
// Applies `n` to every frame in place; vertex and face order unchanged.
void apply_normalization(MeshSequence& seq, const Normalization& n);

// Frames 0, stride, 2*stride, ... (`count` of them; 0 = as many as the sequence has).
// A sequence too short is an InputError that says how many frames it has, unless `pad`:
// then every frame past the end repeats the input's last frame (the animal holds still;
// the reference repeats frames silently, we say so in a warning and in `source_frames`).
struct FrameSelection {
  int64_t count = 0;
  int64_t stride = 1;
  bool pad = false;
};
// Indices into the input sequence, one per output frame.
std::vector<int64_t> select_frame_indices(int64_t available, const FrameSelection& sel, const std::string& where);
MeshSequence select_frames(const MeshSequence& seq, const std::vector<int64_t>& indices);

// What both stages start from: the input read and validated, frames selected, normalised from
// frame 0. Warns (stderr) when frames were padded.
struct PreparedSequence {
  MeshSequence sequence;               // selected frames, normalised
  Normalization normalization;
  std::vector<int64_t> source_frames;  // input frame of each output frame
  int64_t input_frames = 0;
  std::string name;
};
PreparedSequence prepare_sequence(const std::string& path, const FrameSelection& sel);
PreparedSequence prepare_sequence(MeshSequence seq, const std::string& path, const FrameSelection& sel);

// The sequence's name: attrs["name"] when present, else the file name without folder and
// extension ("stdin" for "-").
std::string sequence_name(const MeshSequence& seq, const std::string& path);

}  // namespace dnf::geometry
