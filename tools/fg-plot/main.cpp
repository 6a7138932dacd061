// fg-plot: PNG pictures of envelopes, trajectories (Fig. 7), envelope sweeps (Fig. 6), the
// endoscope view, the arm along a safe trajectory, the cross-section at the tool tip and the
// distance to each inspection target.
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "pictures.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-plot: PNG pictures of envelopes, trajectories, envelope sweeps, the endoscope view, the arm, "
                "cross-sections at the tip and the distance to each inspection target", "fg-plot"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  app.require_subcommand(1);
  app.fallthrough();  // -q, -v, ... also after the subcommand
  fg::plot_tool::Flags f;
  fg::plot_tool::add_flags(app, f);
  return fg::cli::run(app, argc, argv, [&] {
    if (f.width < 0 || f.height < 0) throw fg::InputError("--width/--height: must be positive");
    fg::plot_tool::Picture p;
    if (*f.envelope) p = fg::plot_tool::envelope_picture(f);
    else if (*f.trajectories) p = fg::plot_tool::trajectories_picture(f);
    else if (*f.sweep) p = fg::plot_tool::sweep_picture(f);
    else if (*f.endoscope) p = fg::plot_tool::endoscope_picture(f);
    else if (*f.arm) p = fg::plot_tool::arm_picture(f);
    else if (*f.section) p = fg::plot_tool::section_picture(f);
    else if (*f.targets) p = fg::plot_tool::targets_picture(f);
    std::erase_if(p.inputs, [](const std::string& s) { return s.empty(); });  // not given ("-" is stdin)
    const std::string png = fg::encode_png(p.image);
    fg::OutputSet outputs(p.inputs);
    outputs.add(f.out, [&](std::ostream& o) { o.write(png.data(), static_cast<std::streamsize>(png.size())); });
    if (p.video)
      outputs.add(f.video_path, [&](std::ostream& o) { o.write(p.video->data(), static_cast<std::streamsize>(p.video->size())); });
    outputs.commit();
  });
}
