// Writing a reproduction: table2.csv, table2.md, the figures (rendered by gnuplot into the
// staging area of the output set) and report.html, as one output set; the README assets.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/reproduce.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

namespace {

/// Renders each case's figures into `set`'s staging area (one gnuplot process per case, in
/// parallel, each in its own directory) and registers the SVG and PNG files.
void stage_figures(Reproduction& r, OutputSet& set, int jobs) {
  std::vector<std::string> dirs;
  for (const CaseResult& c : r.cases) {
    const std::string first = "figures/" + c.id + "/" + c.id + "_" + run_figure_keys().front();
    dirs.push_back(fs::path(set.staged_path(first + ".svg")).parent_path().string());
  }
  std::vector<std::vector<FigureFile>> figs(r.cases.size());
  std::vector<std::string> errors(r.cases.size());
  Progress progress("reproduce: figures", static_cast<long>(r.cases.size()));
  tbb::task_arena arena(jobs > 0 ? jobs : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, r.cases.size(), [&](std::size_t i) {
      const CaseResult& c = r.cases[i];
      RunFigureInput in;
      in.title = c.label;
      in.limits = c.limits;
      in.runs = {{"limits on", &c.series_on}, {"limits off", &c.series_off}};
      figs[i] = write_run_figures(in, dirs[i], c.id, &errors[i]);
      progress.advance();
    });
  });
  progress.finish();
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    const std::string& id = r.cases[i].id;
    if (!figs[i].empty()) r.figures[id] = figs[i];
    if (figs[i].size() != run_figure_keys().size()) {
      r.figures_note += (r.figures_note.empty() ? "" : "; ") + id + ": " +
                        (errors[i].empty() ? "some figures missing" : errors[i]);
    }
    for (const FigureFile& f : figs[i]) {
      for (const char* ext : {".svg", ".png"})
        set.add_existing("figures/" + id + "/" + f.stem + ext);
    }
  }
}

}  // namespace

void stage_reproduction(Reproduction& r, OutputSet& set, bool figures, int jobs) {
  set.write("table2.csv", table2_csv(r.rows));
  set.write("table2.md", table2_markdown(r));
  r.figures.clear();
  r.figures_note.clear();
  if (!figures) {
    r.figures_note = "not rendered (--no-figures)";
  } else if (!gnuplot_available()) {
    r.figures_note = "not rendered: gnuplot not found on PATH (install Debian package gnuplot-nox)";
  } else {
    stage_figures(r, set, jobs);
  }
  set.write("report.html", report_html(r, "figures"));
}

std::vector<std::string> write_reproduction(Reproduction& r, const std::string& out_dir,
                                            bool figures, int jobs) {
  OutputSet set(out_dir, "auvdx reproduce");
  stage_reproduction(r, set, figures, jobs);
  set.commit();
  std::vector<std::string> written;
  for (const std::string& f : set.files()) written.push_back((fs::path(out_dir) / f).string());
  return written;
}

std::vector<std::string> readme_asset_names() {
  std::vector<std::string> names{"table2.md"};
  for (const char* ext : {".svg", ".png"}) {
    names.push_back(std::string("reproduce-") + kReadmeFigureCase + "_" + kReadmeFigureKey + ext);
  }
  return names;
}

std::vector<std::string> copy_readme_assets(const Reproduction& r, const std::string& out_dir,
                                            OutputSet& assets) {
  auto copy = [&](const fs::path& from, const std::string& name) {
    std::ifstream in(from, std::ios::binary);
    if (!in) throw InputError(from.string(), "", "cannot read the generated file to copy");
    std::stringstream ss;
    ss << in.rdbuf();
    assets.write(name, ss.str());
  };
  copy(fs::path(out_dir) / "table2.md", "table2.md");
  const auto it = r.figures.find(kReadmeFigureCase);
  if (it != r.figures.end()) {
    for (const FigureFile& f : it->second) {
      if (f.key != kReadmeFigureKey) continue;
      for (const char* ext : {".svg", ".png"}) {
        copy(fs::path(out_dir) / "figures" / kReadmeFigureCase / (f.stem + ext),
             std::string("reproduce-") + f.stem + ext);
      }
    }
  }
  assets.commit();
  std::vector<std::string> written;
  for (const std::string& f : assets.files())
    written.push_back((fs::path(assets.dir()) / f).string());
  return written;
}

}  // namespace auvdx::studies
