#include "core/train/training_set.hpp"

#include "core/labels/label_store.hpp"
#include "core/util/hash.hpp"

namespace gd {

namespace fs = std::filesystem;

TrainingSet TrainingSet::open(const fs::path& path, const TrainingSetOptions& o, Problems& problems,
                              const PreparedFrames::ProgressFn& progress, const std::atomic<bool>* cancel) {
  TrainingSet t;
  t.path_ = path;
  t.shards_ = o.shards;
  std::vector<fs::path> dirs;
  std::optional<Dataset> ds;
  if (is_drive_folder(path)) {
    dirs.push_back(path);
  } else {
    ds.emplace(Dataset::open(path, problems));
    dirs = ds->drive_dirs();
  }
  const std::size_t dataset_drives = dirs.size();
  dirs.insert(dirs.end(), o.aggregated.begin(), o.aggregated.end());
  Fnv64 data, labels;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const fs::path& dir = dirs[k];
    auto d = std::make_unique<Drive>(Drive::open(dir, problems));
    LabelStore store = LabelStore::open_read_only(*d, problems);
    TrackSplit split = ds ? ds->split_of(d->meta().track) : TrackSplit::seen;
    data.add(d->folder_name()).add_value(d->frame_count());
    for (const auto& r : d->frames()) data.add_value(r.steering).add_value(r.t);
    labels.add(d->folder_name()).add(store.hash());
    // Said once per drive, not once per frame: a drive without images has nothing to learn from.
    if (!d->has_images())
      problems.warning(d->path().string(), 0, "frames",
                       "this drive has no images (frames: none): its " + std::to_string(d->frame_count()) +
                           " frames are left out (training and evaluation need frames)");
    t.inputs_.push_back({d.get(), store.segments(), split, k >= dataset_drives});
    t.drives_.push_back(std::move(d));
  }
  t.data_hash_ = data.hex();
  t.label_hash_ = labels.hex();
  std::vector<FrameRef> refs = enumerate_frames(t.inputs_, o.split);
  std::erase_if(refs, [&](const FrameRef& r) {
    return (!o.test_frames && r.split == SampleSplit::test) || (!o.train_frames && r.split == SampleSplit::train);
  });
  // Keys count the frames this command uses, before any shard is set aside.
  for (std::size_t i = 0; i < refs.size(); ++i) refs[i].key = static_cast<std::uint32_t>(i);
  if (o.shards.shards > 1) std::erase_if(refs, [&](const FrameRef& r) { return !o.shards.mine(r.key); });
  GazeProvider gaze(o.variant, o.spec, o.gaze, o.estimated);
  t.frames_ = PreparedFrames::build(t.inputs_, std::move(refs), o.spec, gaze, problems, progress, cancel, o.threads);
  t.cancelled_ = cancel && *cancel;
  t.counts_ = count_frames(t.frames_.refs(), excluded_frame_count(t.inputs_));
  return t;
}

std::vector<TrainingDrive> TrainingSet::training_drives() const {
  std::vector<TrainingDrive> out;
  for (const DriveInput& in : inputs_) {
    if (in.track_split != TrackSplit::seen && !in.train_only) continue;
    const Drive& d = *in.drive;
    out.push_back({d.folder_name(), drive_content_hash(d), d.meta().gaze ? d.meta().gaze->pairing : "none"});
  }
  return out;
}

}  // namespace gd
