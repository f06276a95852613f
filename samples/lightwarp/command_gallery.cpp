// `lightwarp gallery`: every model of a folder under a few looks, as labelled compare
// pictures with their measures, on one HTML page.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "comparison.hpp"
#include "default_graph.hpp"
#include "interrupt.hpp"
#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/scene.hpp"
#include "output_paths.hpp"
#include "render_run.hpp"
#include "render_setup.hpp"
#include "sweep_report.hpp"
#include "validation_gate.hpp"

namespace lw::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHelp =
    "usage: lightwarp gallery --out DIR [--models DIR|FILE|NAME]... [--env FILE] [--up [MODEL=]y|z]...\n"
    "                         [--width W --height H] [--frames N] [--device NAME] [--no-vertex-colors] [--validation]\n"
    "  Renders every .gltf/.glb/.ply/.obj/.stl of the --models folders (and the files or built-in models\n"
    "  named) under four looks, writing DIR/<model>_<look>.png (unwarped | warped | curvature, labelled)\n"
    "  and DIR/index.html, a table of the pictures with their compare measures (docs/reports.md).\n"
    "  --models   default: shared/assets/models in the nearest folder above the executable or the\n"
    "             current directory that has one (../shared/assets/models of a source checkout)\n"
    "  --env      lat-long environment map (default: the procedural sky)\n"
    "  --up       the models' up axis (default y, as glTF says; z: turned to +Y up, as for render),\n"
    "             or one model's, named by its file or built-in name: --up nefertiti.glb=z\n"
    "  --width W --height H   panel size (default 400x300); --frames N (default 1)\n"
    "  --no-vertex-colors     ignore PLY/OBJ vertex colours (default: they are the albedo)\n"
    "  SIGINT/SIGTERM stops at the next frame: index.html lists the pictures written so far (exit 128+signal)\n";

// The looks: the built-in light rig under four BRDFs; the "delta lights" looks switch the
// environment lighting off (env_samples 0) on both the warped and the unwarped side.
struct Look {
    const char* name;
    const char* title;
    const char* material;
    bool environment;
};
constexpr Look kLooks[] = {
    {"lambert", "Lambert, delta lights", "lambert", false},
    {"glossy", "glossy, environment", "glossy", true},
    {"mirror", "mirror, environment", "mirror", true},
    {"toon", "toon, delta lights", "toon", false},
};

struct Cell {
    std::string image;  // file name in the output folder
    ImageComparison measures;
};

struct Row {
    std::string model;
    std::string error;  // why the model did not load; empty when it did
    std::vector<Cell> cells;
};

std::optional<fs::path> defaultModelsFolder() {
    std::vector<fs::path> starts;
    std::error_code error;
    if (const fs::path executable = fs::read_symlink("/proc/self/exe", error); !error) starts.push_back(executable.parent_path());
    if (const fs::path current = fs::current_path(error); !error) starts.push_back(current);
    for (const fs::path& start : starts)
        for (fs::path dir = start;; dir = dir.parent_path()) {
            const fs::path models = dir / "shared" / "assets" / "models";
            if (fs::is_directory(models, error)) return models;
            if (dir == dir.parent_path()) break;
        }
    return std::nullopt;
}

// Every model asked for: the model files of folders (isModelFile, sorted), files and
// built-in names as given (loading reports a bad one on its row).
std::vector<std::string> collectModels(const std::vector<std::string>& requests) {
    std::vector<std::string> models;
    for (const std::string& request : requests) {
        if (!fs::is_directory(request)) {
            models.push_back(request);
            continue;
        }
        std::vector<std::string> found;
        for (const auto& entry : fs::directory_iterator(request))
            if (entry.is_regular_file() && isModelFile(entry.path())) found.push_back(entry.path().string());
        if (found.empty()) throw Error("--models " + request + ": no " + modelFileExtensions() + " file in this folder");
        std::sort(found.begin(), found.end());
        models.insert(models.end(), found.begin(), found.end());
    }
    return models;
}

// The pictures' name of each model: its file's stem, or, where two models share a stem (a
// scan as bunny.glb and bunny.ply), its file name with the dot as '-' (bunny-ply).
std::map<std::string, std::string> pictureNames(const std::vector<std::string>& models) {
    std::map<std::string, size_t> modelsOfStem;
    for (const std::string& model : models) ++modelsOfStem[fs::path(model).stem().string()];
    std::map<std::string, std::string> names;
    for (const std::string& model : models) {
        const fs::path path(model);
        std::string name = path.stem().string();
        if (modelsOfStem[name] > 1) {
            const std::string extension = path.extension().string();
            name += "-" + (extension.empty() ? extension : extension.substr(1));
        }
        names[model] = name;
    }
    return names;
}

// The --up values: a bare y or z for every model, MODEL=y|z for the model of that file (or
// built-in) name; a name that is not among `models` is an error, before any rendering.
struct UpAxes {
    bool zUp = false;
    std::map<std::string, bool> byName;

    static UpAxes parse(const std::vector<std::string>& values, const std::vector<std::string>& models) {
        UpAxes axes;
        for (const std::string& value : values) {
            const size_t equals = value.find('=');
            const bool zUp = parseZUp(equals == std::string::npos ? value : value.substr(equals + 1), "--up " + value);
            if (equals == std::string::npos) {
                axes.zUp = zUp;
                continue;
            }
            const std::string name = value.substr(0, equals);
            if (std::none_of(models.begin(), models.end(), [&](const std::string& m) { return modelName(m) == name; }))
                throw Error("--up " + value + ": no model named '" + name + "' among --models");
            axes.byName[name] = zUp;
        }
        return axes;
    }
    static std::string modelName(const std::string& model) { return fs::path(model).filename().string(); }
    bool zUpFor(const std::string& model) const {
        const auto found = byName.find(modelName(model));
        return found == byName.end() ? zUp : found->second;
    }
};

std::string times(double ratio) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "&times;%.3f", ratio);
    return buffer;
}

void writeIndex(const fs::path& dir, const std::vector<Row>& rows, const RenderSetup& setup, const std::string& environment,
                uint32_t frames, double seconds, bool interrupted) {
    std::ostringstream html;
    html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>lightwarp gallery</title>\n"
            "<style>body{font-family:Helvetica,Arial,sans-serif;margin:2em}table{border-collapse:collapse}"
            "td,th{border:1px solid #ccc;padding:4px;vertical-align:top}th{background:#f0f0f0}"
            "img{display:block;max-width:100%}.error{color:#b00}</style></head><body>\n<h1>lightwarp gallery</h1>\n<p>"
         << setup.width << "x" << setup.height << " panels, " << frames << " frame(s), environment " << escapeXml(environment)
         << ", " << escapeXml(setup.context->properties().deviceName) << ", rendered in ";
    html.precision(3);
    html << seconds
         << " s. Each picture: unwarped | warped | curvature. Measures, warped / unwarped on the linear images before "
            "tone mapping (docs/reports.md): local contrast (standard deviation of log luminance in 5x5 and 11x11 "
            "windows) and mean luminance.</p>\n"
         << (interrupted ? "<p class=\"error\">Interrupted: the models and looks rendered until then.</p>\n" : "")
         << "<table>\n<tr><th>model</th>";
    for (const Look& look : kLooks) html << "<th>" << look.title << "</th>";
    html << "</tr>\n";
    for (const Row& row : rows) {
        html << "<tr><th>" << escapeXml(fs::path(row.model).filename().string()) << "</th>";
        if (!row.error.empty())
            html << "<td class=\"error\" colspan=\"" << std::size(kLooks) << "\">failed: " << escapeXml(row.error) << "</td>";
        for (const Cell& cell : row.cells) {
            const std::string image = escapeXml(cell.image);
            html << "<td><a href=\"" << image << "\"><img src=\"" << image << "\" alt=\"" << image << "\"></a>contrast";
            for (const ContrastComparison& c : cell.measures.contrast) html << " r" << c.radius << " " << times(c.ratio);
            html << ", luminance " << times(cell.measures.luminanceRatio) << "</td>";
        }
        html << "</tr>\n";
    }
    html << "</table>\n</body></html>\n";
    writeFileAtomically(dir / "index.html", html.str());
}

}  // namespace

int runGallery(const Arguments& args) {
    OptionReader options("gallery", args, {"--out", "--models", "--env", "--width", "--height", "--frames", "--device", "--up"},
                         {"--help", "--validation", "--no-vertex-colors"});
    if (options.flag("--help")) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    const auto out = options.value("--out");
    if (!out) throw Error("--out DIR is required (try `lightwarp gallery --help`)");
    const uint32_t frames = options.positiveInt("--frames", 1);
    std::vector<std::string> requests = options.values("--models");
    if (requests.empty()) {
        const auto folder = defaultModelsFolder();
        if (!folder)
            throw Error("no models: no shared/assets/models above the executable or the current directory; use --models");
        requests.push_back(folder->string());
    }
    const std::vector<std::string> models = collectModels(requests);
    const UpAxes upAxes = UpAxes::parse(options.values("--up"), models);
    const std::map<std::string, std::string> pictureOf = pictureNames(models);
    const fs::path dir = *out;
    requireWritableFolder("--out", dir);

    // The scene options of render, at the gallery's default panel size.
    Arguments sceneArgs{"--width",      std::to_string(options.positiveInt("--width", 400)),
                        "--height",     std::to_string(options.positiveInt("--height", 300)),
                        "--techniques", kDefaultTechniques};
    for (const char* name : {"--env", "--device"})
        if (const auto value = options.value(name)) sceneArgs.insert(sceneArgs.end(), {name, *value});
    if (options.flag("--no-vertex-colors")) sceneArgs.push_back("--no-vertex-colors");
    std::set<std::string> sceneOptions = sceneValueOptions();
    sceneOptions.insert("--techniques");
    RenderSetup setup =
        RenderSetup::fromOptions(OptionReader("gallery", sceneArgs, sceneOptions, sceneFlags()), options.flag("--validation"));
    const nlohmann::json environmentSamples = setup.nodes.node("lighting").params().at("env_samples");
    const std::vector<std::string> slots = compareSlots(setup.techniques);

    stopOnInterrupt();
    const auto start = std::chrono::steady_clock::now();
    std::vector<Row> rows;
    size_t failed = 0;
    bool interrupted = false;
    for (const std::string& model : models) {
        if ((interrupted = interruptRequested())) break;
        Row& row = rows.emplace_back(Row{model, {}, {}});
        try {
            setup.zUp = upAxes.zUpFor(model);
            setup.setModel(loadModel(model, printDiagnostic, setup.modelOptions), model);
        } catch (const Error& error) {
            row.error = error.what();
            std::printf("%s: failed: %s\n", model.c_str(), error.what());
            ++failed;
            continue;
        }
        std::string line = fs::path(model).filename().string() + ":";
        for (const Look& look : kLooks) {
            if ((interrupted = interruptRequested())) break;
            for (const char* node : {"lighting", "unwarped"}) {
                setup.nodes.node(node).setParam("material", look.material);
                setup.nodes.node(node).setParam("env_samples", look.environment ? environmentSamples : nlohmann::json(0));
            }
            const RenderResult result = renderAndRead(setup, frames, slots);
            if ((interrupted = result.interrupted)) break;
            Comparison comparison = makeComparison(result.images, setup.techniques);
            const std::string image = pictureOf.at(model) + "_" + look.name + ".png";
            writeImage(dir / image, comparison.picture.width, comparison.picture.height, 4, comparison.picture.texels);
            const ImageComparison& warped = comparison.measures.front().measures;
            line += std::string(" ") + look.name + " (" + ratiosText(warped) + ")";
            row.cells.push_back({image, warped});
        }
        if (interrupted) break;
        std::printf("%s\n", line.c_str());
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    writeIndex(dir, rows, setup, options.value("--env", "procedural sky"), frames, seconds, interrupted);
    if (interrupted) {
        std::fprintf(stderr, "lightwarp gallery: interrupted by %s: %s lists the pictures written so far\n",
                     interruptSignalName().c_str(), (dir / "index.html").string().c_str());
        return interruptExitCode();
    }
    if (failed == models.size()) throw Error("no model could be loaded (" + (dir / "index.html").string() + " lists why)");
    std::printf("wrote %s: %zu models x %zu looks in %.1f s%s\n", (dir / "index.html").string().c_str(), models.size() - failed,
                std::size(kLooks), seconds, failed ? (", " + std::to_string(failed) + " failed to load").c_str() : "");
    return 0;
}

}  // namespace lw::cli
