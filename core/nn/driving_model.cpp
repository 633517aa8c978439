#include "core/nn/driving_model.hpp"

#include "core/nn/check.hpp"
#include "core/nn/model_file.hpp"
#include "core/nn/model_reader.hpp"
#include "core/util/format.hpp"

namespace gd::nn {

using nlohmann::json;

std::string_view to_string(DropoutVariant v) {
  switch (v) {
    case DropoutVariant::uniform:
      return "uniform";
    case DropoutVariant::real:
      return "real";
    case DropoutVariant::estimated:
      return "estimated";
    case DropoutVariant::blob:
      return "blob";
  }
  return "?";
}

std::optional<DropoutVariant> parse_dropout_variant(std::string_view s) {
  for (auto v : {DropoutVariant::uniform, DropoutVariant::real, DropoutVariant::estimated, DropoutVariant::blob})
    if (to_string(v) == s) return v;
  return std::nullopt;
}

float default_dp(DropoutVariant v) { return v == DropoutVariant::uniform ? 0.1f : 0.7f; }

std::string_view to_string(NetworkStatus s) {
  switch (s) {
    case NetworkStatus::trained:
      return "trained";
    case NetworkStatus::initialised:
      return "initialised";
    case NetworkStatus::not_trained:
      return "not_trained";
  }
  return "?";
}

std::optional<NetworkStatus> parse_network_status(std::string_view s) {
  for (auto v : {NetworkStatus::trained, NetworkStatus::initialised, NetworkStatus::not_trained})
    if (to_string(v) == s) return v;
  return std::nullopt;
}

static json network_json(const NetworkInfo& n) {
  return {{"status", to_string(n.status)}, {"frames", n.frames}, {"note", n.note}};
}

json driving_model_header(const DrivingModelInfo& info) {
  json training = info.training.is_object() ? info.training : json::object();
  training["data_hash"] = info.data_hash;
  training["label_hash"] = info.label_hash;
  return {
      {"format", "gazedrop-model"},
      {"kind", "driving"},
      {"architecture", PilotNet::architecture()},
      {"dropout", {{"variant", to_string(info.variant)}, {"dp", std::stod(shortest(info.dp))}}},
      {"input", input_spec_json(info.input, true)},
      {"networks", {{"follow", network_json(info.follow)}, {"overtake", network_json(info.overtake)}}},
      {"training", training},
      {"metrics", info.metrics.is_object() ? info.metrics : json::object()},
      {"extra", info.extra.is_object() ? info.extra : json::object()}};
}

static void add_tensors(std::vector<TensorRef>& out, const std::string& prefix, const PilotNet& net) {
  const ParameterArena& a = net.parameters();
  for (std::size_t i = 0; i < a.entries().size(); ++i) {
    const ParamInfo& p = a.entries()[i];
    out.push_back({prefix + "/" + p.name, std::vector<std::int64_t>(p.dims.begin(), p.dims.end()),
                   a.value({static_cast<int>(i)})});
  }
}

void save_driving_model(const std::filesystem::path& path, const DrivingModelInfo& info, const PilotNet& follow,
                        const PilotNet* overtake) {
  GD_CHECK(info.follow.status != NetworkStatus::not_trained, "the follow network must have weights");
  GD_CHECK((info.overtake.status == NetworkStatus::not_trained) == (overtake == nullptr),
           "pass the overtake network exactly when its status is not not_trained");
  std::vector<TensorRef> tensors;
  add_tensors(tensors, "follow", follow);
  if (overtake) add_tensors(tensors, "overtake", *overtake);
  write_model_file(path, driving_model_header(info), tensors);
}

namespace {

NetworkInfo read_network(ModelReader& r, const json& networks, const std::string& name) {
  NetworkInfo n;
  const std::string field = "networks." + name;
  const json* o = r.get(networks, name, field, json::value_t::object, "an object", true);
  if (!o) return n;
  std::string status = r.string_or(*o, "status", field + ".status", "", true);
  if (auto s = parse_network_status(status))
    n.status = *s;
  else if (o->contains("status") && (*o)["status"].is_string())
    r.error(field + ".status", "expected \"trained\", \"initialised\" or \"not_trained\", found \"" + status + "\"");
  if (auto f = r.get(*o, "frames", field + ".frames", json::value_t::number_integer, "an integer", false))
    n.frames = f->get<std::int64_t>();
  n.note = r.string_or(*o, "note", field + ".note", "");
  return n;
}

}  // namespace

DrivingModel driving_model_from(const ModelFile& file, ThreadPool& pool, Problems* warnings) {
  ModelReader r(file);
  const json& h = file.header();
  DrivingModel model;
  DrivingModelInfo& info = model.info;

  // kind
  const std::string kind = r.string_or(h, "kind", "kind", "", true);
  if (h.contains("kind") && h["kind"].is_string() && kind != "driving")
    throw InputError(file.path(), 0, "kind", "expected \"driving\" (a driving model set), found \"" + kind + "\"");
  // architecture: exactly PilotNet-gray's layer list
  const json expected_arch = PilotNet::architecture();
  if (const json* arch = r.get(h, "architecture", "architecture", json::value_t::object, "an object", true)) {
    const std::string name = r.string_or(*arch, "name", "architecture.name", "", true);
    if (arch->contains("name") && (*arch)["name"].is_string() && name != expected_arch["name"])
      r.error("architecture.name", "expected " + expected_arch["name"].dump() + ", found \"" + name + "\"");
    else if (!arch->contains("input") || (*arch)["input"] != expected_arch["input"])
      r.error("architecture.input", "expected " + expected_arch["input"].dump() + ", found " +
                                        (arch->contains("input") ? (*arch)["input"].dump() : "nothing"));
    else
      r.check_layers(*arch, expected_arch["layers"]);
  }
  // dropout
  if (const json* d = r.get(h, "dropout", "dropout", json::value_t::object, "an object", true)) {
    const std::string v = r.string_or(*d, "variant", "dropout.variant", "", true);
    if (auto pv = parse_dropout_variant(v))
      info.variant = *pv;
    else if (d->contains("variant") && (*d)["variant"].is_string())
      r.error("dropout.variant", "expected \"uniform\", \"real\", \"estimated\" or \"blob\", found \"" + v + "\"");
    if (const json* dp = r.get(*d, "dp", "dropout.dp", json::value_t::number_float, "a number in [0, 1]", true)) {
      double x = dp->get<double>();
      if (!(x >= 0 && x <= 1))
        r.error("dropout.dp", "expected a number in [0, 1], found " + dp->dump());
      else
        info.dp = static_cast<float>(x);
    }
  }
  // input spec: every field optional (defaults), but typed; the size must be the network's.
  if (const json* in = r.get(h, "input", "input", json::value_t::object, "an object", false)) {
    InputSpec& s = info.input;
    if (const json* c = r.get(*in, "crop", "input.crop", json::value_t::object, "an object", false)) {
      s.crop_top = r.number_or(*c, "top", "input.crop.top", s.crop_top);
      s.crop_bottom = r.number_or(*c, "bottom", "input.crop.bottom", s.crop_bottom);
      s.crop_left = r.number_or(*c, "left", "input.crop.left", s.crop_left);
      s.crop_right = r.number_or(*c, "right", "input.crop.right", s.crop_right);
      if (!(s.crop_top >= 0 && s.crop_top < s.crop_bottom && s.crop_bottom <= 1 && s.crop_left >= 0 &&
            s.crop_left < s.crop_right && s.crop_right <= 1))
        r.error("input.crop", "expected 0 <= top < bottom <= 1 and 0 <= left < right <= 1, found " + c->dump());
    }
    // The size is the architecture's; read as integers so that no value can overflow an int.
    std::int64_t size[3] = {s.width, s.height, s.channels};
    const char* keys[3] = {"width", "height", "channels"};
    for (int k = 0; k < 3; ++k)
      if (const json* v =
              r.get(*in, keys[k], std::string("input.") + keys[k], json::value_t::number_integer, "an integer", false))
        size[k] = v->get<std::int64_t>();
    if (size[0] != 200 || size[1] != 66 || size[2] != 1)
      r.error("input", "expected width 200, height 66, channels 1 (the architecture's input), found " +
                           std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" + std::to_string(size[2]));
    s.resize = r.string_or(*in, "resize", "input.resize", s.resize);
    if (const json* nm =
            r.get(*in, "normalisation", "input.normalisation", json::value_t::object, "an object", false)) {
      s.normalisation = r.string_or(*nm, "rule", "input.normalisation.rule", s.normalisation);
      s.scale = r.number_or(*nm, "scale", "input.normalisation.scale", s.scale);
      s.shift = r.number_or(*nm, "shift", "input.normalisation.shift", s.shift);
      if (s.normalisation != "per_image_mean" && s.normalisation != "scale_shift")
        r.error("input.normalisation.rule", "expected \"per_image_mean\" or \"scale_shift\", found \"" + s.normalisation + "\"");
    }
    if (const json* gm = r.get(*in, "gaze_map", "input.gaze_map", json::value_t::object, "an object", false)) {
      s.map_width = static_cast<int>(r.number_or(*gm, "width", "input.gaze_map.width", s.map_width));
      s.map_height = static_cast<int>(r.number_or(*gm, "height", "input.gaze_map.height", s.map_height));
      if (s.map_width < 1 || s.map_height < 1 || s.map_width > 1000 || s.map_height > 1000)
        r.error("input.gaze_map", "expected a size between 1x1 and 1000x1000, found " + gm->dump());
    }
  }
  // networks
  if (const json* nets = r.get(h, "networks", "networks", json::value_t::object, "an object", true)) {
    info.follow = read_network(r, *nets, "follow");
    info.overtake = read_network(r, *nets, "overtake");
    if (info.follow.status == NetworkStatus::not_trained)
      r.error("networks.follow.status",
              "expected \"trained\" or \"initialised\" (the follow network always has weights), found \"not_trained\"");
  }
  // training, metrics, extra
  if (const json* t = r.get(h, "training", "training", json::value_t::object, "an object", false)) {
    info.training = *t;
    info.data_hash = r.string_or(*t, "data_hash", "training.data_hash", "");
    info.label_hash = r.string_or(*t, "label_hash", "training.label_hash", "");
    info.training.erase("data_hash");
    info.training.erase("label_hash");
  }
  if (const json* m = r.get(h, "metrics", "metrics", json::value_t::object, "an object", false)) info.metrics = *m;
  if (const json* e = r.get(h, "extra", "extra", json::value_t::object, "an object", false)) info.extra = *e;
  r.throw_if_errors();

  // The blobs against the architecture: every tensor of every network with weights, nothing else.
  model.follow = std::make_unique<PilotNet>(pool);
  if (info.overtake.status != NetworkStatus::not_trained) model.overtake = std::make_unique<PilotNet>(pool);
  std::vector<bool> used(file.tensors().size(), false);
  r.load_tensors("follow", model.follow->parameters(), used);
  if (model.overtake) r.load_tensors("overtake", model.overtake->parameters(), used);
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i])
      r.error("tensor '" + file.tensors()[i].name + "'",
              "expected only the tensors of the architecture's networks" +
                  std::string(info.overtake.status == NetworkStatus::not_trained &&
                                      file.tensors()[i].name.rfind("overtake/", 0) == 0
                                  ? " (networks.overtake.status is \"not_trained\")"
                                  : "") +
                  ", found an extra tensor");
  r.throw_if_errors();
  if (warnings && !model.overtake)
    warnings->warning(file.path(), 0, "networks.overtake",
                      "the overtake network is not trained" +
                          (info.overtake.note.empty() ? std::string() : " (" + info.overtake.note + ")") +
                          "; the follow network serves overtake frames");
  return model;
}

DrivingModel load_driving_model(const std::filesystem::path& path, ThreadPool& pool, Problems* warnings) {
  return driving_model_from(ModelFile::read(path), pool, warnings);
}

}  // namespace gd::nn
