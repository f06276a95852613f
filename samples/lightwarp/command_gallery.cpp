// `lightwarp gallery`: every model of a folder under a few looks, a picture per technique and
// the techniques side by side, with their measures, on one HTML page (gallery_page.hpp).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>

#include "commands.hpp"
#include "comparison.hpp"
#include "default_graph.hpp"
#include "gallery_page.hpp"
#include "interrupt.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/lit_sphere.hpp"
#include "lightwarp/scene.hpp"
#include "matched_strength.hpp"
#include "output_paths.hpp"
#include "render_run.hpp"
#include "render_setup.hpp"
#include "techniques.hpp"
#include "validation_gate.hpp"

namespace lw::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHelp =
    "usage: lightwarp gallery --out DIR [--models DIR|FILE|NAME]... [--techniques LIST] [--matched [--target-contrast G]]\n"
    "                         [--looks LIST] [--lit-sphere FILE] [--env FILE] [--up [MODEL=]y|z]... [--width W --height H]\n"
    "                         [--frames N] [--device NAME] [--no-vertex-colors] [--set node.param=value]... [--validation]\n"
    "  Renders every .gltf/.glb/.ply/.obj/.stl of the --models folders (and the files or built-in models\n"
    "  named) under the looks (default lambert, glossy, mirror, toon), writing for each model and look\n"
    "  DIR/<model>_<look>_<technique>.png (each technique's picture, full size) and DIR/<model>_<look>.png\n"
    "  (the techniques side by side, labelled), and DIR/index.html: a column per technique with its\n"
    "  measures against unwarped (sortable), a 1:1 slider between unwarped and a technique (docs/reports.md).\n"
    "  --models   default: shared/assets/models in the nearest folder above the executable or the\n"
    "             current directory that has one (../shared/assets/models of a source checkout)\n"
    "  --techniques LIST  the columns, comma-separated, in order (default unwarped,warped,curvature;\n"
    "             unwarped, the one every technique is compared with, is added first when not named):\n";
constexpr const char* kHelpAfterTechniques =
    "  --looks LIST  the rows' looks, comma-separated, in order: lambert (delta lights), glossy, mirror\n"
    "             (environment), toon (delta lights), lit_sphere (a MatCap, warped as a mirror's environment)\n"
    "  --lit-sphere FILE  the lit_sphere look's picture, a square MatCap (default: the procedural clay sphere)\n"
    "  --matched  every technique's strength auto for each model and look: the same local contrast gain\n"
    "             against unwarped (--target-contrast, default 1.2; as render's, docs/techniques.md)\n"
    "  --compensate-luminance  with --matched: the gain alone is sought, each picture at the unwarped\n"
    "             one's mean luminance (as render's)\n"
    "  --env      lat-long environment map (default: the procedural sky)\n"
    "  --up       the models' up axis (default y, as glTF says; z: turned to +Y up, as for render),\n"
    "             or one model's, named by its file or built-in name: --up nefertiti.glb=z\n"
    "  --width W --height H   picture size (default 400x300); --frames N (default 1)\n"
    "  --no-vertex-colors     ignore PLY/OBJ vertex colours (default: they are the albedo)\n"
    "  --set node.param=value a node parameter, as for render (repeatable; e.g. cavity.ridge=0.5 or\n"
    "             radiance_scaling_per_light.scaling=auto); each look then sets lighting.material and\n"
    "             lighting.env_samples (and the Shade nodes follow them)\n"
    "  SIGINT/SIGTERM stops at the next frame: index.html lists the pictures written so far (exit 128+signal)\n";

// The looks: the built-in light rig under the materials; the "delta lights" looks switch the
// environment lighting off (env_samples 0) on both the warped and the unwarped side, and the
// lit sphere needs neither.
struct Look {
    const char* name;
    const char* title;
    const char* material;
    bool environment;
};
constexpr Look kLooks[] = {
    // clang-format off
    {"lambert", "Lambert, delta lights", "lambert", false},
    {"glossy", "glossy, environment", "glossy", true},
    {"mirror", "mirror, environment", "mirror", true},
    {"toon", "toon, delta lights", "toon", false},
    {"lit_sphere", "lit sphere (MatCap)", "lit_sphere", false},
    // clang-format on
};
constexpr const char* kDefaultLooks = "lambert,glossy,mirror,toon";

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

// The --techniques list as the gallery renders it: `unwarped`, the picture every technique is
// compared with, first when not named, and at least one technique besides it.
std::string galleryTechniques(const std::string& list) {
    const std::vector<const Technique*> chosen = parseTechniques(list, "--techniques");
    const bool unwarped =
        std::any_of(chosen.begin(), chosen.end(), [](const Technique* t) { return t->name == std::string("unwarped"); });
    if (unwarped && chosen.size() == 1)
        throw Error("--techniques " + list + ": nothing to compare with unwarped; name another technique");
    return unwarped ? list : "unwarped," + list;
}

}  // namespace

int runGallery(const Arguments& args) {
    OptionReader options("gallery", args,
                         {"--out", "--models", "--techniques", "--target-contrast", "--looks", "--lit-sphere", "--env", "--width",
                          "--height", "--frames", "--device", "--up", "--set"},
                         {"--help", "--validation", "--no-vertex-colors", "--matched", "--compensate-luminance"});
    if (options.flag("--help")) {
        std::printf("%s%s%s", kHelp, techniquesHelp(13).c_str(), kHelpAfterTechniques);
        return 0;
    }
    const auto out = options.value("--out");
    if (!out) throw Error("--out DIR is required (try `lightwarp gallery --help`)");
    const uint32_t frames = options.positiveInt("--frames", 1);
    const std::string techniqueList = galleryTechniques(options.value("--techniques", kDefaultTechniques));
    const std::vector<const Look*> looks =
        parseNameList(options.value("--looks", kDefaultLooks), "--looks", std::span<const Look>(kLooks), "look");
    const std::string litSphere = options.value("--lit-sphere", "");
    if (!litSphere.empty()) loadLitSphere(litSphere, "--lit-sphere");  // checked before any model renders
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

    // The scene options of render, at the gallery's default picture size.
    Arguments sceneArgs{"--width",      std::to_string(options.positiveInt("--width", 400)),
                        "--height",     std::to_string(options.positiveInt("--height", 300)),
                        "--techniques", techniqueList};
    for (const char* name : {"--env", "--device", "--target-contrast"})
        if (const auto value = options.value(name)) sceneArgs.insert(sceneArgs.end(), {name, *value});
    for (const char* name : {"--no-vertex-colors", "--matched", "--compensate-luminance"})
        if (options.flag(name)) sceneArgs.push_back(name);
    for (const std::string& assignment : options.values("--set")) sceneArgs.insert(sceneArgs.end(), {"--set", assignment});
    std::set<std::string> sceneOptions = sceneValueOptions(), flags = sceneFlags();
    sceneOptions.insert({"--techniques", "--target-contrast"});
    flags.insert({"--matched", "--compensate-luminance"});
    RenderSetup setup = RenderSetup::fromOptions(OptionReader("gallery", sceneArgs, sceneOptions, flags),
                                                 options.flag("--validation"), HostInputs{.choosesAutoStrengths = true});
    const nlohmann::json environmentSamples = setup.nodes.node("lighting").params().at("env_samples");
    setup.setParam("lighting", "lit_sphere", litSphere);  // and on the Shade nodes that follow it
    const std::vector<std::string> slots = compareSlots(setup.techniques);

    GalleryPage page;
    page.width = setup.width;
    page.height = setup.height;
    page.frames = frames;
    page.environment = options.value("--env", "procedural sky");
    page.device = setup.context->properties().deviceName;
    for (const Technique* technique : setup.techniques) page.techniques.push_back(technique->name);

    stopOnInterrupt();
    const auto start = std::chrono::steady_clock::now();
    size_t failed = 0;
    for (const std::string& model : models) {
        if ((page.interrupted = interruptRequested())) break;
        GalleryModel& row = page.models.emplace_back(GalleryModel{fs::path(model).filename().string(), {}, {}});
        try {
            setup.zUp = upAxes.zUpFor(model);
            setup.setModel(loadModel(model, printDiagnostic, setup.modelOptions), model);
        } catch (const Error& error) {
            row.error = error.what();
            std::printf("%s: failed: %s\n", model.c_str(), error.what());
            ++failed;
            continue;
        }
        std::string line = row.name + ":";
        for (const Look* lookPointer : looks) {
            const Look& look = *lookPointer;
            if ((page.interrupted = interruptRequested())) break;
            // On `lighting`, and so on the Shade nodes that follow it (unwarped, the per-light scaling).
            setup.setParam("lighting", "material", look.material);
            setup.setParam("lighting", "env_samples", look.environment ? environmentSamples : nlohmann::json(0));
            const MatchedRender render = renderMatched(setup, frames, slots);
            const RenderResult& result = render.result;
            if ((page.interrupted = result.interrupted)) break;
            const Comparison comparison = makeComparison(result.images, setup.techniques);
            const std::string stem = pictureOf.at(model) + "_" + look.name;
            GalleryLook& cell = row.looks.emplace_back(GalleryLook{look.title, stem + ".png", {}});
            for (const Technique* technique : setup.techniques) {
                GalleryPicture& picture =
                    cell.pictures.emplace_back(GalleryPicture{technique->name, stem + "_" + technique->name + ".png", {}});
                const ImageRGBA32F& panel = result.images.at(technique->display);
                writeImage(dir / picture.file, panel.width, panel.height, 4, panel.texels);
                for (const TechniqueMeasures& measured : comparison.measures)
                    if (measured.technique == technique->name) picture.measures = measured.measures;
                for (const StrengthChoice& choice : render.choices.value_or(std::vector<StrengthChoice>{}))
                    if (choice.technique == technique) picture.strength = strengthText(choice);
            }
            writeImage(dir / cell.comparePicture, comparison.picture.width, comparison.picture.height, 4,
                       comparison.picture.texels);
            line += std::string(" ") + look.name;
            if (!comparison.measures.empty()) line += " (" + ratiosText(comparison.measures) + ")";
            if (render.choices) line += " (" + choicesText(*render.choices) + ")";
        }
        if (page.interrupted) break;
        std::printf("%s\n", line.c_str());
    }
    page.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    writeGalleryPage(dir / "index.html", page);
    if (page.interrupted) {
        std::fprintf(stderr, "lightwarp gallery: interrupted by %s: %s lists the pictures written so far\n",
                     interruptSignalName().c_str(), (dir / "index.html").string().c_str());
        return interruptExitCode();
    }
    if (failed == models.size()) throw Error("no model could be loaded (" + (dir / "index.html").string() + " lists why)");
    std::printf("wrote %s: %zu models x %zu looks x %zu techniques in %.1f s%s\n", (dir / "index.html").string().c_str(),
                models.size() - failed, looks.size(), page.techniques.size(), page.seconds,
                failed ? (", " + std::to_string(failed) + " failed to load").c_str() : "");
    return 0;
}

}  // namespace lw::cli
