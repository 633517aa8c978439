// `gazedrop import udacity LOG --out DRIVE ...` and `gazedrop import gaze --format F FILE --drive DRIVE ...`:
// convert public recordings into drive folders (core/import/) and print what was done (--json: as JSON).
#include <filesystem>
#include <iostream>
#include <optional>

#include "app/command_table.hpp"
#include "core/import/datad_drive.hpp"
#include "core/import/dreyeve_drive.hpp"
#include "core/import/gaze_import.hpp"
#include "core/import/udacity.hpp"
#include "core/import/video_import.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace fs = std::filesystem;

namespace {

std::string lines_of(const ReasonCount& r) {
  std::string s;
  for (std::size_t i = 0; i < r.first_lines.size(); ++i) s += (i ? ", " : "") + std::to_string(r.first_lines[i]);
  if (r.count > static_cast<long>(r.first_lines.size())) s += ", ...";
  return (r.first_lines.size() == 1 ? "line " : "lines ") + s;
}

void print_tally(const char* label, const ReasonTally& t) {
  bool first = true;
  for (const auto& r : t.items()) {
    std::cout << "  " << (first ? label : "          ") << " " << r.count << " " << r.reason << " (" << lines_of(r)
              << ")\n";
    first = false;
  }
}

void print_list(const char* label, const std::vector<std::string>& items) {
  bool first = true;
  for (const auto& s : items) {
    std::cout << "  " << (first ? label : "          ") << " " << s << "\n";
    first = false;
  }
}

std::string percent(long part, long whole) {
  return whole > 0 ? fixed(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + "%" : "n/a";
}

void print_report(const ImportReport& r) {
  // dreyeve-drive has samples only without the roof camera's video (else gaze maps, in "converted").
  const bool gaze = r.importer != "udacity" && r.importer != "video" &&
                    !(r.importer == "dreyeve-drive" && r.pairing.empty()),
             frames = r.importer == "udacity" || r.importer == "datad-drive" || r.importer == "video" ||
                      r.importer == "dreyeve-drive";
  std::cout << "imported " << r.importer << (gaze && !frames ? " gaze " : " ") << r.input << " -> " << r.drive << "\n";
  std::cout << "  rows       " << r.rows_read << " read, " << r.rejected.total() << " rejected\n";
  print_tally("rejected  ", r.rejected);
  if (gaze) {
    std::cout << "  samples    " << r.written << " written, " << r.valid << " valid (" << percent(r.valid, r.written)
              << ")\n";
    print_tally("invalid   ", r.invalid);
    if (r.invalid.total() > r.written - r.valid)
      std::cout << "             (a sample is counted under every reason that applies)\n";
    if (!frames)
      std::cout << "  rate       " << fixed(r.rate_hz, 2) << " Hz in the file (median step "
                << fixed(1000 * r.median_interval_s, 2) << " ms); " << fixed(r.drive_rate_hz, 2)
                << " Hz in drive time\n";
    std::cout << "  aligned    " << r.alignment << "\n";
    if (r.overlap) {
      const TimeOverlap& o = *r.overlap;
      std::cout << "  overlap    gaze " << fixed(o.gaze_start, 3) << " .. " << fixed(o.gaze_end, 3) << " s, frames "
                << fixed(o.drive_start, 3) << " .. " << fixed(o.drive_end, 3) << " s: " << fixed(o.overlap_s, 3)
                << " s (" << fixed(100 * o.drive_fraction, 1) << "% of the drive); " << o.frames_covered << " of "
                << o.frame_count << " frames have a valid sample in the " << shortest(o.window_s) << " s before them\n";
    }
    std::cout << "  pairing    " << r.pairing
              << (r.pairing == "synthetic" ? " (--synthetic: gaze and frames from different recordings)"
                                           : " (gaze recorded with these frames)")
              << "\n";
  }
  if (frames) {
    std::cout << "  frames     " << (r.frames_written > 0 ? r.frames_written : r.written) << " written\n";
    std::cout << "  rate       " << fixed(r.rate_hz, 2) << " fps over the drive (median step "
              << fixed(1000 * r.median_interval_s, 1) << " ms); drive.json fps " << fixed(r.drive_rate_hz, 3)
              << (r.importer == "datad-drive" ? " (the mean)" : " (the median)") << "\n";
  }
  if (r.resampled)
    std::cout << "  resampled  " << r.resampled->matched << " frames matched a row, " << r.resampled->interpolated
              << " interpolated, " << r.resampled->held << " not covered (labelled exclude)\n";
  print_list("converted ", r.conversions);
  print_list("note      ", r.notes);
}

int finish(const ImportReport& r, bool json) {
  if (json)
    std::cout << to_json(r).dump(2) << "\n";
  else
    print_report(r);
  return exit_ok;
}

struct UdacityCli {
  UdacityOptions o;
  std::string log, out;
  bool json = false;
};

struct DatadCli {
  DatadDriveOptions o;
  std::string file, out, frame_size;
  bool json = false;
};

struct VideoCli {
  VideoImportOptions o;
  std::string video, out, steering;
  std::optional<double> fps;
  bool json = false;
};

struct DreyeveCli {
  DreyeveDriveOptions o;
  std::string run, out;
  bool json = false;
};

struct GazeCli {
  GazeImportOptions o;
  std::string format, file, drive, align = "time", frame_size, clock_zone;
  bool json = false;
};

}  // namespace

void add_import_command(CLI::App& app, CommandTable& table) {
  CLI::App* imp = app.add_subcommand("import", "Convert recordings in public formats into drive folders");
  imp->require_subcommand(1);

  auto u = std::make_shared<UdacityCli>();
  CLI::App* us = imp->add_subcommand("udacity", "A Udacity simulator driving_log.csv (and its IMG/) into a new drive");
  us->add_option("LOG", u->log, "driving_log.csv; with or without its header, fields separated by ',' or ', '")
      ->required();
  us->add_option("--out", u->out, "The new drive folder (refused when not empty, unless --force)")->required();
  us->add_option("--camera", u->o.camera, "Which camera's images become the frames")
      ->check(CLI::IsMember({"center", "left", "right"}))
      ->capture_default_str();
  us->add_option(
        "--steering-scale", u->o.steering_scale_deg,
        "Degrees of road-wheel angle per unit of the log's steering in [-1,1]; positive = right, as in the simulator")
      ->capture_default_str();
  us->add_flag("--skip-missing", u->o.skip_missing,
               "Import without the rows whose image is missing or unreadable (else refused)");
  us->add_flag("--force", u->o.force, "Replace the drive in a non-empty --out folder (refused when it holds labels)");
  us->add_option("--fps", u->o.fallback_fps, "Frame rate used only when the image names carry no increasing timestamps")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  us->add_option("--track", u->o.track, "The drive's track name (decides seen/unseen in a dataset)")
      ->capture_default_str();
  us->add_option("--split-gaps", u->o.split_gaps_s,
                 "S: one drive per continuous stretch, cut where frames are more than S seconds apart "
                 "(<out>-1, <out>-2, ...); gaps over 5 frame steps are reported either way")
      ->check(CLI::PositiveNumber);
  us->add_flag("--json", u->json, "Print the import report as JSON");
  us->footer(
      "Image paths are relative to the log's folder, or absolute; an absolute path that does not exist here\n"
      "(e.g. C:\\...\\IMG\\center_....jpg) is looked up as <logdir>/IMG/<basename>. Frame times come from the\n"
      "names (center_2016_12_01_13_30_48_287.jpg); speed mph -> m/s. Frames are hard-linked (else copied).\n"
      "Exit status: 0 = imported, 1 = refused (nothing written), 2 = usage error.");
  table.add(us, [u] {
    return guarded(
        [&] {
          u->o.log = u->log;
          u->o.out = u->out;
          return finish(import_udacity(u->o), u->json);
        },
        u->json);
  });

  auto v = std::make_shared<VideoCli>();
  CLI::App* vs = imp->add_subcommand(
      "video", "A video (MP4/H.264, AVI/MJPG, MKV, ...) and a table of its signals into a new video drive");
  vs->add_option("VIDEO", v->video, "The video file; hard-linked (else copied) into the drive")->required();
  vs->add_option("--out", v->out, "The new drive folder (refused when not empty, unless --force)")->required();
  vs->add_option("--steering", v->steering,
                 "CSV of signals: steering, and speed and the overtake button when it has them; one row per "
                 "frame, or timestamped with --time-column");
  vs->add_option("--steering-column", v->o.steering_column, "The steering column's name")->capture_default_str();
  vs->add_option("--steering-unit", v->o.steering_unit,
                 "deg, rad, or norm:K (a value in [-1, 1] times K degrees, e.g. norm:25 for Udacity's)")
      ->capture_default_str();
  vs->add_option("--time-column", v->o.time_column,
                 "The table's time column (s); the rows are then resampled to the frames' times. Without it, "
                 "row i is frame i");
  vs->add_option("--speed-column", v->o.speed_column, "The speed column (default: 'speed' when present)");
  vs->add_option("--speed-unit", v->o.speed_unit, "m/s, km/h or mph")
      ->check(CLI::IsMember({"m/s", "km/h", "mph"}))
      ->capture_default_str();
  vs->add_option("--overtake-column", v->o.overtake_column,
                 "The overtake button column, 0/1 (default: 'overtake_button' when present)");
  vs->add_option("--offset", v->o.offset_s, "Seconds added to the table's times to give the video's")
      ->capture_default_str();
  vs->add_option("--fps", v->fps,
                 "Frame i at i / F s instead of the video's own times (for files whose timestamps are wrong)")
      ->check(CLI::PositiveNumber);
  vs->add_option("--track", v->o.track, "The drive's track name")->capture_default_str();
  vs->add_flag("--force", v->o.force, "Replace the drive in a non-empty --out folder");
  vs->add_flag("--json", v->json, "Print the import report as JSON");
  vs->footer(
      "The video is indexed once (every frame's time and the key frames, kept in the drive's .gazedrop/), so\n"
      "that any frame is found quickly and exactly. Frames the table does not cover (outside its times, or in\n"
      "a gap of more than 5 of its median steps) keep the nearest row's values and are labelled exclude.\n"
      "Exit status: 0 = imported, 1 = refused (nothing written), 2 = usage error.");
  table.add(vs, [v] {
    return guarded(
        [&] {
          v->o.video = v->video;
          v->o.out = v->out;
          if (!v->steering.empty()) v->o.signals = v->steering;
          v->o.fps = v->fps;
          Progress progress("indexing " + fs::path(v->video).filename().string(), 0);
          auto r = import_video(v->o, [&](long done, long total) {
            progress.set_total(total);
            progress.update(done);
          });
          progress.finish();
          return finish(r.report, v->json);
        },
        v->json);
  });

  auto dr = std::make_shared<DreyeveCli>();
  CLI::App* drs = imp->add_subcommand(
      "dreyeve", "A DR(eye)VE run folder (speed, course, gaze; video_garmin.avi when present) into a new drive");
  drs->add_option("RUN_DIR", dr->run, "The run's folder, e.g. DREYEVE_DATA/01")->required();
  drs->add_option("--out", dr->out, "The new drive folder")->required();
  drs->add_option("--wheelbase", dr->o.wheelbase_m,
                  "Metres, for the steering derived from the course (DR(eye)VE records no steering angle)")
      ->capture_default_str();
  drs->add_option("--track", dr->o.track, "The drive's track name")->capture_default_str();
  drs->add_flag("--force", dr->o.force, "Replace the drive in a non-empty --out folder");
  drs->add_flag("--json", dr->json, "Print the import report as JSON");
  drs->footer(
      "With video_garmin.avi: a video drive of the roof camera, its gaze the projected fixation maps of\n"
      "video_saliency.avi (as gaze_maps/). Without it: a drive without frames whose frame is the glasses' view,\n"
      "with etg_samples.txt's gaze aligned by frame_gar. docs/importers.md says what is derived and how.");
  table.add(drs, [dr] {
    return guarded(
        [&] {
          dr->o.run_dir = dr->run;
          dr->o.out = dr->out;
          Progress progress("importing " + fs::path(dr->run).filename().string(), 0);
          auto r = import_dreyeve_drive(dr->o, [&](long done, long total) {
            progress.set_total(total);
            progress.update(done);
          });
          progress.finish();
          return finish(r, dr->json);
        },
        dr->json);
  });

  auto dd = std::make_shared<DatadCli>();
  CLI::App* ds = imp->add_subcommand(
      "datad", "A DATAD feature_N.csv (steering, speed, gaze; no images) into a new drive without frames");
  ds->add_option("FILE", dd->file, "feature_N.csv")->required();
  ds->add_option("--out", dd->out, "The new drive folder")->required();
  ds->add_option("--frame-size", dd->frame_size,
                 "WxH pixels of the surround screen the gaze points are in (DATAD: 5760x1010, three screens)")
      ->required()
      ->check([](const std::string& v) {
        return parse_frame_size(v) ? std::string() : "expected WxH, e.g. 5760x1010, found '" + v + "'";
      });
  ds->add_option("--steering-scale", dd->o.steering_scale_deg,
                 "Road-wheel degrees per unit of CARLA's steer in [-1,1] (its default vehicle: 70)")
      ->capture_default_str();
  ds->add_option("--track", dd->o.track, "The drive's track name")->capture_default_str();
  ds->add_flag("--force", dd->o.force, "Replace the drive in a non-empty --out folder");
  ds->add_flag("--json", dd->json, "Print the import report as JSON");
  table.add(ds, [dd] {
    return guarded(
        [&] {
          dd->o.file = dd->file;
          dd->o.out = dd->out;
          dd->o.frame_size = parse_frame_size(dd->frame_size);
          return finish(import_datad_drive(dd->o), dd->json);
        },
        dd->json);
  });

  auto g = std::make_shared<GazeCli>();
  CLI::App* gs =
      imp->add_subcommand("gaze", "Attach an eye tracker's gaze samples to an existing drive (writes gaze.csv)");
  gs->add_option("--format", g->format,
                 "pupil (gaze_positions.csv), tobii (Pro SDK CSV), tobii-tsv (Studio / Pro Lab), "
                 "dreyeve (etg_samples.txt), datad (feature_N.csv)")
      ->check(CLI::IsMember({"pupil", "tobii", "tobii-tsv", "dreyeve", "datad"}))
      ->required();
  gs->add_option("FILE", g->file, "The tracker's export")->required();
  gs->add_option("--drive", g->drive, "The drive folder to attach the gaze to")->required();
  gs->add_option("--align", g->align,
                 "time: t_drive = (t_gaze - t_gaze_first) * R + S; index: the file's frame index "
                 "(Pupil world_index, DR(eye)VE frame_gar) -> drive frame, + S; clock: the wall clocks the "
                 "files carry (the drive's from import udacity/datad; Pupil info.player.json, Tobii system_time_stamp "
                 "or Recording date/time), + S")
      ->check(CLI::IsMember({"time", "index", "clock"}))
      ->capture_default_str();
  gs->add_option("--offset", g->o.alignment.offset_s, "S: seconds added to the aligned times")->capture_default_str();
  gs->add_option("--rate", g->o.alignment.rate,
                 "R: the drive seconds per second of the gaze file's clock (--align time)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  gs->add_option("--frame-size", g->frame_size,
                 "WxH pixels that map the file's pixel coordinates to [0,1] "
                 "(dreyeve: default 960x720; tobii-tsv: default the export's screen or media size; datad: required)")
      ->check([](const std::string& s) {
        return parse_frame_size(s) ? std::string() : "expected WxH, e.g. 960x720, found '" + s + "'";
      });
  gs->add_option("--clock-zone", g->clock_zone,
                 "+HH:MM: the zone of a local wall clock (Udacity names, Tobii Studio), for --align clock when the "
                 "other clock is UTC (local = UTC + zone)")
      ->check([](const std::string& v) {
        return parse_zone_offset(v) ? std::string() : "expected +HH:MM or -HH:MM, e.g. +01:00, found '" + v + "'";
      });
  gs->add_option("--min-confidence", g->o.read.min_confidence, "Pupil: samples below are kept with valid = 0")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  gs->add_flag("--synthetic", g->o.synthetic,
               "The gaze and the frames come from different recordings: drive.json records \"pairing\": \"synthetic\" "
               "(default: \"recorded\", the gaze was recorded with these frames)");
  gs->add_flag("--force", g->o.force, "Replace the drive's existing gaze.csv");
  gs->add_flag("--json", g->json, "Print the import report as JSON");
  gs->footer(
      "By default the first gaze sample is aligned to the drive's t = 0. Takes the drive's lock (refused while\n"
      "the drive is open in the review TUI); gaze.csv and drive.json are replaced atomically, and drive.json\n"
      "keeps its other keys. Exit status: 0 = imported, 1 = refused (the drive unchanged), 2 = usage error.");
  table.add(gs, [g] {
    return guarded(
        [&] {
          g->o.format = *parse_gaze_format(g->format);
          g->o.file = g->file;
          g->o.drive = g->drive;
          g->o.alignment.align = g->align == "index"   ? GazeAlign::index
                                 : g->align == "clock" ? GazeAlign::clock
                                                       : GazeAlign::time;
          if (!g->clock_zone.empty()) {
            g->o.alignment.zone_offset_s = parse_zone_offset(g->clock_zone);
            if (!g->o.alignment.zone_offset_s)
              throw InputError("", 0, "--clock-zone", "expected +HH:MM or -HH:MM, found '" + g->clock_zone + "'");
          }
          if (!g->frame_size.empty()) g->o.read.frame_size = parse_frame_size(g->frame_size);
          return finish(import_gaze(g->o), g->json);
        },
        g->json);
  });
}

}  // namespace gd::app
