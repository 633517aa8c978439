#include "core/nn/model_reader.hpp"

#include <algorithm>

namespace gd::nn {

namespace {
std::string shape_str(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}
}  // namespace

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
