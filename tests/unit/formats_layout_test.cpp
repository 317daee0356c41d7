// The one field description and token layout (common/formats): layer shapes and dictionary
// feature pieces against the paper's numbers, JSON round trips and refusals.
#include <gtest/gtest.h>

#include "common/cli/preset.hpp"
#include "common/formats/field_config.hpp"
#include "common/formats/token_layout.hpp"
#include "common/io/error.hpp"

using namespace dnf::formats;

namespace {

FieldConfig config_from_preset(const nlohmann::json& p, const std::string& kind) {
  const auto& s = p["shape_field"];
  const auto& m = p["motion_field"];
  nlohmann::json j;
  if (kind == "shape")
    j = {{"kind", "shape"}, {"code_dims", {s["code_dim"]}}, {"frequencies", s["frequencies"]}, {"width", s["width"]},
         {"depth", s["depth"]}, {"skip_layer", s["skip_layer"]}, {"output_dim", 1}, {"output", "tanh"}};
  else
    j = {{"kind", "motion"}, {"code_dims", {s["code_dim"], m["code_dim"]}}, {"frequencies", m["frequencies"]},
         {"width", m["width"]}, {"depth", m["depth"]}, {"skip_layer", m["skip_layer"]}, {"output_dim", 3},
         {"output", "offset"}};
  return FieldConfig::from_json(j, "test");
}

std::vector<int64_t> lengths(const TokenLayout& t) {
  std::vector<int64_t> v;
  for (const auto& p : t) v.push_back(p.length);
  return v;
}

}  // namespace

TEST(DictionaryLayout, PaperShapeAndMotionPieces) {
  const auto paper = dnf::cli::load_preset("paper");
  const FieldConfig shape = config_from_preset(paper, "shape");
  EXPECT_EQ(shape.input_dim(), 435);
  const auto st = token_layout(shape, paper["shape_dict"]["k"].get<int64_t>(), paper["shape_dict"]["r"].get<int64_t>());
  EXPECT_EQ(lengths(st), (std::vector<int64_t>{384, 640, 640, 640, 333, 640, 640, 640, 640, 257}));
  EXPECT_EQ(layout_size(st), 5454);
  EXPECT_EQ(st[0].name, "code");
  EXPECT_EQ(st[4].name, "layer3");
  EXPECT_EQ(st[4].offset, 384 + 3 * 640);

  const FieldConfig motion = config_from_preset(paper, "motion");
  EXPECT_EQ(motion.input_dim(), 819);
  const auto mt =
      token_layout(motion, paper["motion_dict"]["k"].get<int64_t>(), paper["motion_dict"]["r"].get<int64_t>());
  EXPECT_EQ(lengths(mt), (std::vector<int64_t>{384, 1280, 1280, 1280, 717, 1280, 1280, 1280, 1280, 515}));
  EXPECT_EQ(layout_size(mt), 10576);
}

TEST(DictionaryLayout, LayerShapesFollowTheSkip) {
  const auto paper = dnf::cli::load_preset("paper");
  const auto s = config_from_preset(paper, "shape").layer_shapes();
  ASSERT_EQ(s.size(), 9u);
  EXPECT_EQ(s[0].in, 435);
  EXPECT_EQ(s[0].out, 512);
  EXPECT_EQ(s[3].out, 77);
  EXPECT_EQ(s[4].in, 512);
  EXPECT_EQ(s[8].out, 1);
  EXPECT_EQ(config_from_preset(paper, "shape").kept_ranks(384),
            (std::vector<int64_t>{384, 384, 384, 77, 384, 384, 384, 384, 1}));
}

TEST(DictionaryLayout, JsonRoundTripAndErrors) {
  const FieldConfig c = FieldConfig::from_json(
      R"({"kind":"shape","code_dims":[8],"frequencies":2,"width":32,"depth":8,"skip_layer":4,"output_dim":1,"output":"tanh","weight_norm":true})",
      "t");
  // frequencies 0 is a valid network (the encoding is pi x alone): nn and the dictionary once disagreed.
  EXPECT_NO_THROW(FieldConfig::from_json(
      R"({"kind":"shape","code_dims":[8],"frequencies":0,"width":32,"depth":8,"skip_layer":4,"output_dim":1,"output":"tanh"})", "t"));
  const auto t = token_layout(c, 6, 3);
  const auto back = layout_from_json(layout_to_json(t), "t");
  ASSERT_EQ(back.size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].name, t[i].name);
    EXPECT_EQ(back[i].length, t[i].length);
    EXPECT_EQ(back[i].offset, t[i].offset);
  }
  EXPECT_EQ(FieldConfig::from_json(c.to_json(), "t").to_json(), c.to_json());
  // Width too small for the skip input, wrong code_dims count, unknown kind.
  EXPECT_THROW(FieldConfig::from_json(R"({"kind":"shape","code_dims":[40],"frequencies":2,"width":32,"depth":8,"skip_layer":4,"output_dim":1,"output":"tanh"})", "t"),
               dnf::InputError);
  EXPECT_THROW(FieldConfig::from_json(R"({"kind":"motion","code_dims":[4],"frequencies":2,"width":32,"depth":8,"skip_layer":4,"output_dim":3,"output":"offset"})", "t"),
               dnf::InputError);
  EXPECT_THROW(FieldConfig::from_json(R"({"kind":"color","code_dims":[4],"frequencies":2,"width":32,"depth":8,"skip_layer":4,"output_dim":3,"output":"offset"})", "t"),
               dnf::InputError);
  // A missing key, a mistyped one and a damaged attribute text name the place, never a JSON library error.
  EXPECT_THROW(FieldConfig::from_json(R"({"kind":"shape","code_dims":[4]})", "t"), dnf::InputError);
  EXPECT_THROW(FieldConfig::from_json(R"({"kind":"shape","code_dims":"4","frequencies":2,"width":32,"depth":8,"skip_layer":4,"output_dim":1,"output":"tanh"})", "t"), dnf::InputError);
  EXPECT_THROW(FieldConfig::from_json(nlohmann::json("{\"kind\": "), "t"), dnf::InputError);
  EXPECT_THROW(layout_from_json(R"([{"name":"code","length":0}])", "t"), dnf::InputError);
}
