#include "core/nn/model_reader.hpp"

#include <algorithm>

namespace gd::nn {

const ModelReader::json* ModelReader::get(const json& obj, const std::string& key, const std::string& field,
                                          json::value_t type, const char* expected, bool required) {
  if (!obj.is_object() || !obj.contains(key)) {
    if (required) error(field, std::string("expected ") + expected + ", found nothing");
    return nullptr;
  }
  const json& v = obj[key];
  bool ok = type == json::value_t::number_float     ? v.is_number()
            : type == json::value_t::number_integer ? v.is_number_integer()
                                                    : v.type() == type;
  if (!ok) {
    error(field, std::string("expected ") + expected + ", found " + v.dump());
    return nullptr;
  }
  return &v;
}

std::string ModelReader::string_or(const json& obj, const std::string& key, const std::string& field,
                                   const std::string& fallback, bool required) {
  const json* v = get(obj, key, field, json::value_t::string, "a string", required);
  return v ? v->get<std::string>() : fallback;
}

double ModelReader::number_or(const json& obj, const std::string& key, const std::string& field, double fallback,
                              bool required) {
  const json* v = get(obj, key, field, json::value_t::number_float, "a number", required);
  return v ? v->get<double>() : fallback;
}

InputSpec ModelReader::read_input_spec(const json& header, const InputSpec& defaults, const InputSpecRules& rules) {
  InputSpec s = defaults;
  const json* in = get(header, "input", "input", json::value_t::object, "an object", false);
  if (!in) return s;
  if (const json* c = get(*in, "crop", "input.crop", json::value_t::object, "an object", false)) {
    s.crop_top = number_or(*c, "top", "input.crop.top", s.crop_top);
    s.crop_bottom = number_or(*c, "bottom", "input.crop.bottom", s.crop_bottom);
    s.crop_left = number_or(*c, "left", "input.crop.left", s.crop_left);
    s.crop_right = number_or(*c, "right", "input.crop.right", s.crop_right);
    if (rules.whole_frame) {
      if (s.crop_top != 0 || s.crop_bottom != 1 || s.crop_left != 0 || s.crop_right != 1)
        error("input.crop",
              "expected the whole frame (top 0, bottom 1, left 0, right 1: the output covers the "
              "whole frame), found " +
                  c->dump());
    } else if (!(s.crop_top >= 0 && s.crop_top < s.crop_bottom && s.crop_bottom <= 1 && s.crop_left >= 0 &&
                 s.crop_left < s.crop_right && s.crop_right <= 1)) {
      error("input.crop", "expected 0 <= top < bottom <= 1 and 0 <= left < right <= 1, found " + c->dump());
    }
  }
  // The size is the architecture's; read as integers so that no value can overflow an int.
  std::int64_t size[3] = {s.width, s.height, s.channels};
  const char* keys[3] = {"width", "height", "channels"};
  for (int k = 0; k < 3; ++k)
    if (const json* v =
            get(*in, keys[k], std::string("input.") + keys[k], json::value_t::number_integer, "an integer", false))
      size[k] = v->get<std::int64_t>();
  if (rules.check_size && (size[0] != defaults.width || size[1] != defaults.height || size[2] != defaults.channels))
    error("input", "expected width " + std::to_string(defaults.width) + ", height " + std::to_string(defaults.height) +
                       ", channels " + std::to_string(defaults.channels) + " (the architecture's input), found " +
                       std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" + std::to_string(size[2]));
  s.resize = string_or(*in, "resize", "input.resize", s.resize);
  if (s.resize != "INTER_AREA") error("input.resize", "expected \"INTER_AREA\", found \"" + s.resize + "\"");
  if (const json* nm = get(*in, "normalisation", "input.normalisation", json::value_t::object, "an object", false)) {
    s.normalisation = string_or(*nm, "rule", "input.normalisation.rule", s.normalisation);
    s.scale = number_or(*nm, "scale", "input.normalisation.scale", s.scale);
    s.shift = number_or(*nm, "shift", "input.normalisation.shift", s.shift);
    if (s.normalisation != "per_image_mean" && s.normalisation != "scale_shift")
      error("input.normalisation.rule",
            "expected \"per_image_mean\" or \"scale_shift\", found \"" + s.normalisation + "\"");
  }
  if (!rules.gaze_map) return s;
  if (const json* gm = get(*in, "gaze_map", "input.gaze_map", json::value_t::object, "an object", false)) {
    s.map_width = static_cast<int>(number_or(*gm, "width", "input.gaze_map.width", s.map_width));
    s.map_height = static_cast<int>(number_or(*gm, "height", "input.gaze_map.height", s.map_height));
    if (s.map_width < 1 || s.map_height < 1 || s.map_width > 1000 || s.map_height > 1000)
      error("input.gaze_map", "expected a size between 1x1 and 1000x1000, found " + gm->dump());
  }
  return s;
}

TrainingRecord ModelReader::read_training(const json& header) {
  TrainingRecord t;
  if (const json* training = get(header, "training", "training", json::value_t::object, "an object", false)) {
    t.training = *training;
    t.data_hash = string_or(*training, "data_hash", "training.data_hash", "");
    t.label_hash = string_or(*training, "label_hash", "training.label_hash", "");
    t.training.erase("data_hash");
    t.training.erase("label_hash");
  }
  if (const json* m = get(header, "metrics", "metrics", json::value_t::object, "an object", false)) t.metrics = *m;
  if (const json* e = get(header, "extra", "extra", json::value_t::object, "an object", false)) t.extra = *e;
  return t;
}

void ModelReader::check_layers(const json& arch, const json& expected) {
  if (!arch.contains("layers") || !arch["layers"].is_array()) {
    error("architecture.layers", "expected an array of layers");
    return;
  }
  const json& layers = arch["layers"];
  for (std::size_t i = 0; i < std::max(layers.size(), expected.size()); ++i) {
    const std::string field = "architecture.layers[" + std::to_string(i) + "]";
    if (i >= layers.size()) return error(field, "expected " + expected[i].dump() + ", found nothing (too few layers)");
    if (i >= expected.size()) return error(field, "expected no more layers, found " + layers[i].dump());
    if (layers[i] != expected[i]) return error(field, "expected " + expected[i].dump() + ", found " + layers[i].dump());
  }
}

void ModelReader::load_tensors(const std::string& prefix, ParameterArena& arena, std::vector<bool>& used) {
  for (std::size_t i = 0; i < arena.entries().size(); ++i) {
    const ParamInfo& p = arena.entries()[i];
    const std::string name = prefix + "/" + p.name;
    const std::vector<std::int64_t> want(p.dims.begin(), p.dims.end());
    const StoredTensor* t = file_.find(name);
    if (!t) {
      error("tensor '" + name + "'", "expected a tensor of shape " + shape_str(want) + ", found nothing");
      continue;
    }
    used[static_cast<std::size_t>(t - file_.tensors().data())] = true;
    if (t->shape != want) {
      error("tensor '" + name + "': shape", "expected " + shape_str(want) + ", found " + shape_str(t->shape));
      continue;
    }
    file_.copy_values(*t, arena.value({static_cast<int>(i)}));
  }
}

void ModelReader::throw_if_errors() const {
  if (problems_.has_errors()) throw InputError(problems_);
}

}  // namespace gd::nn
