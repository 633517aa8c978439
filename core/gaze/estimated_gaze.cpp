#include "core/gaze/estimated_gaze.hpp"

#include <deque>
#include <map>
#include <mutex>
#include <set>

#include "core/drive/dataset.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/util/problem.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

std::string estimate_command(const fs::path& where) {
  return "`gazedrop gaze estimate " + (where.empty() ? std::string("DATASET") : where.string()) + " --model GAZEMODEL`";
}

class CachedEstimatedGaze final : public EstimatedGazeSource {
 public:
  explicit CachedEstimatedGaze(EstimatedGazeMaps maps) : maps_(std::move(maps)) {}
  std::optional<cv::Mat> map(long frame) override {
    if (!maps_.has(frame)) return std::nullopt;
    return maps_.map(frame);
  }
  bool available() const override { return maps_.count() > 0; }
  std::string description() const override {
    return "cached estimates of gaze model " + (maps_.model_file.empty() ? maps_.model_identity : maps_.model_file) +
           " (" + maps_.model_identity + ")";
  }

 private:
  EstimatedGazeMaps maps_;
};

// Runs the model on the frames asked for; keeps the most recent maps (the TUI asks twice per move).
class ModelEstimatedGaze final : public EstimatedGazeSource {
 public:
  ModelEstimatedGaze(const Drive& drive, std::shared_ptr<nn::GazeEstimator> estimator, std::string path)
      : drive_(drive), estimator_(std::move(estimator)), path_(std::move(path)) {}
  std::optional<cv::Mat> map(long frame) override {
    if (frame < 0 || frame >= drive_.frame_count() || !drive_.has_images()) return std::nullopt;
    for (const auto& [f, m] : recent_)
      if (f == frame) return m;
    cv::Mat m = estimator_->estimate(*drive_.image(frame));  // InputError when the frame cannot be decoded
    recent_.emplace_front(frame, m);
    if (recent_.size() > 32) recent_.pop_back();
    return m;
  }
  bool available() const override { return drive_.has_images() && drive_.frame_count() > 0; }
  std::string description() const override {
    return "computed on demand by gaze model " + path_ + " (no cache; " + estimate_command({}) + " makes one)";
  }

 private:
  Drive drive_;                                   // a copy: the caller's may move (it shares the decoded-frame cache)
  std::shared_ptr<nn::GazeEstimator> estimator_;  // shared with the other drives of the dataset
  std::string path_;
  std::deque<std::pair<long, cv::Mat>> recent_;
};

std::string first_problem(const InputError& e) {
  return e.problems().items().empty() ? std::string(e.what()) : e.problems().items().front().str();
}

}  // namespace

std::unique_ptr<EstimatedGazeSource> open_cached_estimated_gaze(const Drive& drive,
                                                                const std::optional<std::string>& identity) {
  std::string why;
  std::optional<EstimatedGazeMaps> maps =
      identity ? read_estimated_gaze_cache(drive, *identity, &why) : read_newest_estimated_gaze_cache(drive, &why);
  if (maps) return std::make_unique<CachedEstimatedGaze>(std::move(*maps));
  return std::make_unique<NoEstimatedGaze>(why);
}

SharedGazeModel::SharedGazeModel(fs::path path) : path_(std::move(path)) {
  try {
    identity_ = nn::gaze_model_identity(path_);
  } catch (const InputError& e) {
    error_ = "gaze model not usable: " + first_problem(e);
  }
}

SharedGazeModel::~SharedGazeModel() = default;

std::shared_ptr<nn::GazeEstimator> SharedGazeModel::estimator() {
  if (estimator_ || !error_.empty()) return estimator_;
  try {
    estimator_ = std::make_shared<nn::GazeEstimator>(path_, 1, 8);
  } catch (const InputError& e) {
    error_ = "gaze model not usable: " + first_problem(e);  // drives with a cache still use it
  }
  return estimator_;
}

std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive,
                                                         const std::optional<fs::path>& gaze_model) {
  return open_estimated_gaze(drive, gaze_model ? std::make_shared<SharedGazeModel>(*gaze_model) : nullptr);
}

std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive,
                                                         const std::shared_ptr<SharedGazeModel>& gaze_model) {
  if (!gaze_model) {
    std::string why;
    if (auto maps = read_newest_estimated_gaze_cache(drive, &why))
      return std::make_unique<CachedEstimatedGaze>(std::move(*maps));
    return std::make_unique<NoEstimatedGaze>("no estimated gaze maps (" + why +
                                             ") and no gaze model named: " + estimate_command({}) + " makes them");
  }
  if (!gaze_model->identity()) return std::make_unique<NoEstimatedGaze>(gaze_model->error());
  if (auto maps = read_estimated_gaze_cache(drive, *gaze_model->identity()))
    return std::make_unique<CachedEstimatedGaze>(std::move(*maps));
  // The model is checked first: a damaged file is what the user must hear about, images or not.
  std::shared_ptr<nn::GazeEstimator> estimator = gaze_model->estimator();
  if (!estimator) return std::make_unique<NoEstimatedGaze>(gaze_model->error());
  if (!drive.has_images())
    return std::make_unique<NoEstimatedGaze>("the drive has no images, so the gaze model " +
                                             gaze_model->path().string() + " cannot estimate its gaze");
  return std::make_unique<ModelEstimatedGaze>(drive, std::move(estimator), gaze_model->path().string());
}

void require_usable_gaze_model(const fs::path& path, const std::string& option) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path.string(), 0, option, "not found (expected a gaze model file)");
  try {
    nn::ThreadPool pool(1);
    nn::load_gaze_model(path, pool);
  } catch (const InputError& e) {
    const auto& items = e.problems().items();
    std::string why = e.what();
    if (!items.empty())  // the file is named once, by this message
      why = items.front().file == path.string()
                ? (items.front().field.empty() ? "" : items.front().field + ": ") + items.front().message
                : items.front().str();
    throw InputError(path.string(), 0, option, "cannot be used as a gaze model: " + why);
  }
}

std::optional<fs::path> gaze_model_for(const std::optional<fs::path>& named, const Dataset* dataset,
                                       MissingGazeModel missing) {
  if (named) return named;
  if (!dataset) return std::nullopt;
  auto m = dataset->gaze_model_path();
  std::error_code ec;
  if (m && missing == MissingGazeModel::none && !fs::is_regular_file(*m, ec)) return std::nullopt;
  return m;
}

std::optional<fs::path> gaze_model_for(const std::optional<fs::path>& named, const std::optional<fs::path>& dataset_dir,
                                       MissingGazeModel missing) {
  if (named || !dataset_dir) return named;
  try {
    Problems ignored;
    const Dataset ds = Dataset::open(*dataset_dir, ignored);
    return gaze_model_for(named, &ds, missing);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

std::optional<fs::path> gaze_model_for_drive(const fs::path& drive_dir, const std::optional<fs::path>& named,
                                             MissingGazeModel missing) {
  return gaze_model_for(named, named ? std::nullopt : dataset_of_drive(drive_dir), missing);
}

std::string estimated_gaze_identity(const Drive& drive, const std::optional<fs::path>& gaze_model) {
  const std::optional<fs::path> model = gaze_model_for_drive(drive.path(), gaze_model, MissingGazeModel::none);
  if (model) {
    try {
      return nn::gaze_model_identity(*model);
    } catch (const InputError&) {
    }
  }
  if (auto maps = read_newest_estimated_gaze_cache(drive)) return maps->model_identity;
  return "none";
}

struct SharedEstimatedGaze::Impl {
  std::optional<std::string> identity;
  std::optional<fs::path> model;
  std::mutex mutex;
  std::map<std::string, std::unique_ptr<EstimatedGazeSource>> sources;  // by drive folder
  std::map<std::string, std::shared_ptr<SharedGazeModel>> models;       // by model path, read once
  std::shared_ptr<SharedGazeModel> model_at(const std::optional<fs::path>& path) {
    if (!path) return nullptr;
    auto& m = models[path->string()];
    if (!m) m = std::make_shared<SharedGazeModel>(*path);
    return m;
  }
};

SharedEstimatedGaze::SharedEstimatedGaze(std::optional<std::string> identity, std::optional<fs::path> model)
    : impl_(std::make_unique<Impl>()) {
  impl_->identity = std::move(identity);
  impl_->model = std::move(model);
}

SharedEstimatedGaze::~SharedEstimatedGaze() = default;

cv::Mat SharedEstimatedGaze::map(const Drive& drive, long frame) {
  std::lock_guard lock(impl_->mutex);
  auto& source = impl_->sources[drive.path().string()];
  if (!source) {
    if (impl_->model && !impl_->identity)
      source = open_estimated_gaze(drive, impl_->model_at(impl_->model));
    else if (impl_->identity)
      source = open_cached_estimated_gaze(drive, impl_->identity);
    else
      source = open_estimated_gaze(
          drive, impl_->model_at(gaze_model_for_drive(drive.path(), std::nullopt, MissingGazeModel::none)));
  }
  auto m = source->map(frame);
  return m ? *m : cv::Mat();
}

std::string require_cached_estimates(const std::vector<fs::path>& drive_dirs, const std::optional<fs::path>& gaze_model,
                                     const fs::path& dataset) {
  std::vector<Drive> drives;
  Problems ignored;
  for (const auto& dir : drive_dirs) drives.push_back(Drive::open(dir, ignored, 1u << 20));
  std::string identity;
  if (gaze_model) {
    identity = nn::gaze_model_identity(*gaze_model);  // InputError when unreadable
  } else {
    // The newest cache of the first drive that has one names the model; every drive must have it.
    for (const auto& d : drives)
      if (auto m = read_newest_estimated_gaze_cache(d)) {
        identity = m->model_identity;
        break;
      }
    if (identity.empty())
      throw InputError(dataset.string(), 0, "",
                       "expected estimated gaze maps cached in the drives' .gazedrop/ folders, found none: run " +
                           estimate_command(dataset) + " first");
  }
  Problems missing;
  for (const auto& d : drives) {
    std::string why;
    if (!read_estimated_gaze_cache(d, identity, &why))
      missing.error(d.path().string(), 0, "",
                    "expected the estimated gaze maps of gaze model " + (gaze_model ? gaze_model->string() : identity) +
                        ", found " + why);
  }
  if (missing.has_errors()) {
    missing.error(dataset.string(), 0, "",
                  "run " + estimate_command(dataset) + (gaze_model ? "" : " (with the gaze model you mean)") +
                      " to cache the estimated maps of every drive");
    throw InputError(missing);
  }
  return identity;
}

}  // namespace gd
