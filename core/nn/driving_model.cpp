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
  return {{"format", "gazedrop-model"},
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
  info.input = r.read_input_spec(h, InputSpec{}, {.whole_frame = false, .check_size = true, .gaze_map = true});
  // networks
  if (const json* nets = r.get(h, "networks", "networks", json::value_t::object, "an object", true)) {
    info.follow = read_network(r, *nets, "follow");
    info.overtake = read_network(r, *nets, "overtake");
    if (info.follow.status == NetworkStatus::not_trained)
      r.error("networks.follow.status",
              "expected \"trained\" or \"initialised\" (the follow network always has weights), found \"not_trained\"");
  }
  // training, metrics, extra
  r.read_training(h).move_into(info);
  r.throw_if_errors();

  // The blobs against the architecture: every tensor of every network with weights, nothing else.
  // zero_weights: load_tensors sets every weight (a missing one is an error), no initialisation needed.
  model.follow = std::make_unique<PilotNet>(pool, zero_weights);
  if (info.overtake.status != NetworkStatus::not_trained)
    model.overtake = std::make_unique<PilotNet>(pool, zero_weights);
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
