#include "core/nn/gaze_model.hpp"

#include <cstring>

#include "core/nn/check.hpp"
#include "core/nn/model_reader.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "core/util/problem.hpp"

namespace gd::nn {

using nlohmann::json;

InputSpec gaze_input_spec(const GazeNetConfig& c) {
  InputSpec s;
  s.crop_top = 0.0;
  s.crop_bottom = 1.0;
  s.crop_left = 0.0;
  s.crop_right = 1.0;
  s.width = c.width;
  s.height = c.height;
  s.channels = 1;
  s.resize = "INTER_AREA";
  s.normalisation = "scale_shift";
  s.scale = 2.0 / 255.0;
  s.shift = -1.0;
  s.map_width = c.width;
  s.map_height = c.height;
  return s;
}

static json output_json(const GazeNetConfig& c) {
  return {{"activation", "sigmoid"},
          {"width", c.width},
          {"height", c.height},
          {"covers", "whole frame"},
          {"meaning", "the real gaze map divided by its maximum; divide by the sum for a distribution"}};
}

json gaze_model_header(const GazeModelInfo& info) {
  json training = info.training.is_object() ? info.training : json::object();
  training["data_hash"] = info.data_hash;
  training["label_hash"] = info.label_hash;
  return {{"format", "gazedrop-model"},
          {"kind", "gaze"},
          {"architecture", GazeGenerator::architecture(info.config)},
          {"input", input_spec_json(info.input, false)},
          {"output", output_json(info.config)},
          {"training", training},
          {"metrics", info.metrics.is_object() ? info.metrics : json::object()},
          {"extra", info.extra.is_object() ? info.extra : json::object()}};
}

void save_gaze_model(const std::filesystem::path& path, const GazeModelInfo& info, const GazeGenerator& generator) {
  GD_CHECK(generator.config() == info.config, "the generator's config must be the info's");
  std::vector<TensorRef> tensors;
  const ParameterArena& a = generator.parameters();
  for (std::size_t i = 0; i < a.entries().size(); ++i) {
    const ParamInfo& p = a.entries()[i];
    tensors.push_back({"generator/" + p.name, std::vector<std::int64_t>(p.dims.begin(), p.dims.end()),
                       a.value({static_cast<int>(i)})});
  }
  write_model_file(path, gaze_model_header(info), tensors);
}

std::string file_identity(std::string_view bytes) { return content_identity(bytes); }

std::string gaze_model_identity(const std::filesystem::path& path) {
  return file_identity(read_model_file_bytes(path));
}

GazeModel gaze_model_from(const ModelFile& file, ThreadPool& pool, std::string identity) {
  const json& h = file.header();
  ModelReader r(file);
  GazeModel model;
  model.path = file.path();
  model.identity = std::move(identity);
  GazeModelInfo& info = model.info;

  const std::string kind = r.string_or(h, "kind", "kind", "", true);
  if (h.contains("kind") && h["kind"].is_string() && kind != "gaze")
    throw InputError(file.path(), 0, "kind",
                     "expected \"gaze\" (a gaze network), found \"" + kind + "\"" +
                         (kind == "driving" ? " (a driving model set: use it with --model, not as a gaze model)" : ""));
  // architecture: its config, then the layer list derived from it, entry by entry.
  bool config_ok = false;
  if (const json* arch = r.get(h, "architecture", "architecture", json::value_t::object, "an object", true)) {
    const std::string name = r.string_or(*arch, "name", "architecture.name", "", true);
    const json* in = r.get(*arch, "input", "architecture.input", json::value_t::array, "[1, H, W]", true);
    const json* widths =
        r.get(*arch, "widths", "architecture.widths", json::value_t::array, "an array of 5 channel counts", true);
    if (arch->contains("name") && (*arch)["name"].is_string() && name != "unet-gaze") {
      r.error("architecture.name", "expected \"unet-gaze\", found \"" + name + "\"");
    } else if (in && widths) {
      GazeNetConfig& c = info.config;
      bool shape_ok = in->size() == 3 && (*in)[0] == 1 && (*in)[1].is_number_integer() && (*in)[2].is_number_integer();
      if (!shape_ok) {
        r.error("architecture.input", "expected [1, H, W], found " + in->dump());
      } else {
        c.height = (*in)[1].get<int>();
        c.width = (*in)[2].get<int>();
      }
      bool widths_ok = widths->size() == 5;
      for (const auto& v : *widths) widths_ok = widths_ok && v.is_number_integer();
      if (!widths_ok) {
        r.error("architecture.widths", "expected an array of 5 integers, found " + widths->dump());
      } else {
        for (std::size_t i = 0; i < 5; ++i) c.widths[i] = (*widths)[i].get<int>();
      }
      if (shape_ok && widths_ok) {
        const std::string problem = check_gaze_net_config(c);
        if (!problem.empty()) {
          r.error("architecture." + problem.substr(0, problem.find(':')), problem.substr(problem.find(':') + 2));
        } else {
          const json want = GazeGenerator::architecture(c);
          if (!arch->contains("output") || (*arch)["output"] != want["output"])
            r.error("architecture.output", "expected " + want["output"].dump() + " (the input's size), found " +
                                               (arch->contains("output") ? (*arch)["output"].dump() : "nothing"));
          r.check_layers(*arch, want["layers"]);
          config_ok = true;
        }
      }
    }
  }
  // input: every field optional (defaults from the config), but typed and consistent with the network.
  info.input = r.read_input_spec(h, gaze_input_spec(info.config),
                                 {.whole_frame = true, .check_size = config_ok, .gaze_map = false});
  info.input.map_width = info.config.width;
  info.input.map_height = info.config.height;
  // output: the activation must be the generator's.
  if (const json* out = r.get(h, "output", "output", json::value_t::object, "an object", true)) {
    const std::string act = r.string_or(*out, "activation", "output.activation", "", true);
    if (out->contains("activation") && (*out)["activation"].is_string() && act != "sigmoid")
      r.error("output.activation", "expected \"sigmoid\", found \"" + act + "\"");
  }
  r.read_training(h).move_into(info);
  r.throw_if_errors();

  // The tensors against the architecture: exactly the generator's, by name and shape.
  model.generator = std::make_unique<GazeGenerator>(pool, info.config, zero_weights);  // load_tensors sets every one
  ParameterArena& a = model.generator->parameters();
  std::vector<bool> used(file.tensors().size(), false);
  r.load_tensors("generator", a, used);
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i])
      r.error("tensor '" + file.tensors()[i].name + "'",
              "expected only the generator's tensors of the architecture, found an extra tensor");
  r.throw_if_errors();
  return model;
}

GazeModel load_gaze_model(const std::filesystem::path& path, ThreadPool& pool) {
  std::string bytes = read_model_file_bytes(path);
  std::string identity = file_identity(bytes);
  return gaze_model_from(ModelFile::parse(std::move(bytes), path.string()), pool, std::move(identity));
}

GazeEstimator::GazeEstimator(const std::filesystem::path& model, int threads, int batch)
    : pool_(std::make_unique<ThreadPool>(threads)), model_(load_gaze_model(model, *pool_)), batch_(batch) {
  GD_CHECK(batch > 0, "batch > 0");
}

GazeEstimator::GazeEstimator(GazeModel model, std::unique_ptr<ThreadPool> pool, int batch)
    : pool_(std::move(pool)), model_(std::move(model)), batch_(batch) {
  GD_CHECK(batch > 0 && pool_, "batch > 0 and a pool");
  model_.generator->set_pool(*pool_);
}

void GazeEstimator::prepare(const cv::Mat& frame, float* input) const {
  const InputSpec& s = model_.info.input;
  cv::Mat img = prepare_image(frame, s);
  GD_CHECK(img.isContinuous() && img.type() == CV_8UC1, "prepared image");
  normalise_pixels(img.ptr<std::uint8_t>(), static_cast<std::size_t>(s.width) * s.height, s, input);
}

cv::Mat GazeEstimator::estimate(const cv::Mat& frame) {
  std::vector<cv::Mat> maps;
  estimate(std::span<const cv::Mat>(&frame, 1), maps);
  return maps.front();
}

void GazeEstimator::estimate(std::span<const cv::Mat> frames, std::vector<cv::Mat>& maps) {
  const GazeNetConfig& c = model_.info.config;
  const std::size_t per = static_cast<std::size_t>(c.width) * c.height;
  maps.resize(frames.size());
  for (std::size_t at = 0; at < frames.size(); at += static_cast<std::size_t>(batch_)) {
    const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(batch_), frames.size() - at));
    Tensor x = input_.tensor(model_.generator->input_shape(n));
    pool_->run(n, [&](int i, int) { prepare(frames[at + static_cast<std::size_t>(i)], x.sample(i)); });
    ConstTensor y = model_.generator->predict(x);
    for (int i = 0; i < n; ++i) {
      cv::Mat m(c.height, c.width, CV_32F);
      std::memcpy(m.ptr<float>(), y.sample(i), sizeof(float) * per);
      maps[at + static_cast<std::size_t>(i)] = m;
    }
  }
}

}  // namespace gd::nn
