// The report's 3D models: .glb bytes checked and shipped twice, as models/<id>.glb and as a
// classic script models/<id>.glb.js that registers the bytes as base64 (pages opened from
// file:// may not fetch() files or load ES modules).
#pragma once
#include <string>
#include <vector>

#include "common/io/mesh.hpp"

namespace dnf::report {

std::string base64(const std::vector<char>& bytes);  // RFC 4648, with padding

// Checks the glTF 2.0 binary header and chunk layout; throws InputError naming `where`.
void check_glb(const std::vector<char>& bytes, const std::string& where);

// A name usable as a file name and an HTML id: [A-Za-z0-9_.-], anything else becomes '_'.
std::string model_id(const std::string& prefix, const std::string& name);

// Writes DIR/models/<id>.glb and DIR/models/<id>.glb.js.
void write_model(const std::string& dir, const std::string& id, const std::vector<char>& glb);

// A sequence (first `max_frames` frames, 0 = all) as an animated .glb, with the project's writer.
std::vector<char> sequence_glb(const MeshSequence& seq, double fps, int64_t max_frames, const std::string& name);

}  // namespace dnf::report
