// Reading a tracker export: the streaming reader the importers use against the whole-file CsvFile,
// on a synthetic Pupil gaze_positions.csv of 240 Hz rows (21 columns, ~360 bytes a row, like the
// real export) written once to a temp file. Report the ratio of the two, measured in one run:
//   build/bench_import --benchmark_filter=Pupil
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/import/gaze_import.hpp"
#include "core/import/table_reader.hpp"
#include "core/util/csv.hpp"

namespace {

// rows of a Pupil export at 240 Hz; the file is kept for the whole run and removed at exit.
const std::string& pupil_file(long rows) {
  static std::string path;
  static long made = 0;
  if (made == rows) return path;
  path = (std::filesystem::temp_directory_path() / ("gazedrop-bench-pupil-" + std::to_string(rows) + ".csv")).string();
  std::ofstream f(path, std::ios::binary);
  f << "gaze_timestamp,world_index,confidence,norm_pos_x,norm_pos_y,base_data,gaze_point_3d_x,gaze_point_3d_y,"
       "gaze_point_3d_z,eye_center0_3d_x,eye_center0_3d_y,eye_center0_3d_z,gaze_normal0_x,gaze_normal0_y,gaze_normal0_"
       "z,"
       "eye_center1_3d_x,eye_center1_3d_y,eye_center1_3d_z,gaze_normal1_x,gaze_normal1_y,gaze_normal1_z\n";
  char line[512];
  for (long i = 0; i < rows; ++i) {
    const double t = 1216.218711 + static_cast<double>(i) / 240.0;
    std::snprintf(line, sizeof line,
                  "%.6f,%ld,0.9995887329674578,0.46200690434431324,0.285159265953997,%.6f-0 %.6f-1,-18.81266101362914,"
                  "40.27881928284971,223.3180081295077,10.261640445157894,0.22649833546368825,-42.643778210866586,"
                  "-0.1079293731751228,0.14599866449787485,0.9833797030500793,-39.039407883294786,13.800833224552342,"
                  "-22.030575376828658,0.08214781231923823,0.10899162297551612,0.9906425001242006\n",
                  t, i / 8, t, t);
    f << line;
  }
  made = rows;
  std::atexit([] { std::remove(path.c_str()); });
  return path;
}

void BM_Pupil_stream_read(benchmark::State& state) {
  const std::string& path = pupil_file(state.range(0));
  for (auto _ : state) {
    gd::ImportReport report;
    gd::RawGaze g = gd::read_pupil_gaze(path, {}, report);
    benchmark::DoNotOptimize(g.samples.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * static_cast<long>(std::filesystem::file_size(path)));
}

// Only splitting the rows, as CsvFile (whole file in memory) and as TableReader (streamed).
void BM_Pupil_rows_csvfile(benchmark::State& state) {
  const std::string& path = pupil_file(state.range(0));
  for (auto _ : state) {
    gd::CsvFile f = gd::CsvFile::read(path);
    benchmark::DoNotOptimize(f.rows().data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<long>(std::filesystem::file_size(path)));
}

void BM_Pupil_rows_tablereader(benchmark::State& state) {
  const std::string& path = pupil_file(state.range(0));
  for (auto _ : state) {
    gd::TableReader in(path);
    std::size_t fields = 0;
    while (in.next()) fields += in.row().fields.size();
    benchmark::DoNotOptimize(fields);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<long>(std::filesystem::file_size(path)));
}

}  // namespace

// 240 Hz: 14,400 rows a minute; 864,000 an hour.
BENCHMARK(BM_Pupil_rows_csvfile)->Arg(14400)->Arg(864000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pupil_rows_tablereader)->Arg(14400)->Arg(864000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pupil_stream_read)->Arg(14400)->Arg(864000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
