// `lightwarp view` under Xvfb on lavapipe with validation: scripted input (orbit drag,
// parameter change, split view between two techniques, resize, the docked panel), shader hot
// reload, and the no-display error. Screenshots are the presented swapchain images, read back
// by the viewer; headless `lightwarp render` runs give what the image area must hold.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gpu_test.hpp"
#include "lightwarp/image_io.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

struct RunResult {
    int exitCode;
    std::string output;
};

std::string readText(const fs::path& file) {
    std::ifstream in(file);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

RunResult finish(FILE* process, const fs::path& log) {
    const int status = pclose(process);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(log)};
}

// Starts `environment lightwarp view ARGUMENTS` under xvfb-run with its output in `log`.
FILE* startViewer(const std::string& environment, const std::string& arguments, const fs::path& log) {
    const std::string command = environment + " xvfb-run -a -s '-screen 0 1024x768x24' " + LIGHTWARP_CLI + " view " + arguments +
                                " > " + log.string() + " 2>&1";
    return popen(command.c_str(), "w");
}

bool haveXvfb() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

// CI installs xvfb (scripts/setup.sh): there its absence is a failure, on a dev machine a skip.
#define REQUIRE_XVFB()                                                                         \
    do {                                                                                       \
        if (haveXvfb()) break;                                                                 \
        if (std::getenv("CI")) FAIL() << "xvfb-run is missing (scripts/setup.sh installs it)"; \
        GTEST_SKIP() << "xvfb-run is missing: apt-get install xvfb xauth";                     \
    } while (0)

struct Region {
    uint32_t x0, y0, x1, y1;
};

// The image without the status line at the bottom (it names the last screenshot written).
Region whole(const ImageRGBA32F& image) { return {0, 0, image.width, image.height - 50}; }

double luminance(const ImageRGBA32F& image, uint32_t x, uint32_t y) {
    const float* t = &image.texels[(size_t(y) * image.width + x) * 4];
    return 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
}

double meanLuminance(const ImageRGBA32F& image, Region r) {
    double sum = 0;
    for (uint32_t y = r.y0; y < r.y1; ++y)
        for (uint32_t x = r.x0; x < r.x1; ++x) sum += luminance(image, x, y);
    return sum / (double(r.x1 - r.x0) * (r.y1 - r.y0));
}

double stddevLuminance(const ImageRGBA32F& image) {
    const Region r = whole(image);
    const double mean = meanLuminance(image, r);
    double sum = 0;
    for (uint32_t y = r.y0; y < r.y1; ++y)
        for (uint32_t x = r.x0; x < r.x1; ++x) sum += std::pow(luminance(image, x, y) - mean, 2);
    return std::sqrt(sum / (double(r.x1 - r.x0) * (r.y1 - r.y0)));
}

// Mean absolute RGB difference between region `r` of `a` and the region of its size at
// (bx, by) in `b`.
double meanDifferenceAt(const ImageRGBA32F& a, Region r, const ImageRGBA32F& b, uint32_t bx, uint32_t by) {
    EXPECT_LE(r.x1, a.width);
    EXPECT_LE(r.y1, a.height);
    EXPECT_LE(bx + (r.x1 - r.x0), b.width);
    EXPECT_LE(by + (r.y1 - r.y0), b.height);
    if (r.x1 > a.width || r.y1 > a.height || bx + (r.x1 - r.x0) > b.width || by + (r.y1 - r.y0) > b.height) return 0;
    double sum = 0;
    for (uint32_t y = r.y0; y < r.y1; ++y)
        for (uint32_t x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < 3; ++c) {
                const size_t i = (size_t(y) * a.width + x) * 4 + c;
                const size_t j = (size_t(by + y - r.y0) * b.width + bx + x - r.x0) * 4 + c;
                sum += std::abs(a.texels[i] - b.texels[j]);
            }
    return sum / (3.0 * (r.x1 - r.x0) * (r.y1 - r.y0));
}

// Mean absolute RGB difference over a region of two images of one size.
double meanDifference(const ImageRGBA32F& a, const ImageRGBA32F& b, Region r) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.width != b.width || a.height != b.height) return 0;
    return meanDifferenceAt(a, r, b, r.x0, r.y0);
}

double toDisplay(float linear) {
    return linear <= 0.0031308f ? 12.92 * linear : 1.055 * std::pow(double(linear), 1 / 2.4) - 0.055;
}

// Mean |display(b) - (1 - display(a))| over RGB: zero when b shows a's colours inverted.
double meanInvertedDifference(const ImageRGBA32F& a, const ImageRGBA32F& b, Region r) {
    double sum = 0;
    for (uint32_t y = r.y0; y < r.y1; ++y)
        for (uint32_t x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < 3; ++c) {
                const size_t i = (size_t(y) * a.width + x) * 4 + c;
                sum += std::abs(toDisplay(b.texels[i]) - (1.0 - toDisplay(a.texels[i])));
            }
    return sum / (3.0 * (r.x1 - r.x0) * (r.y1 - r.y0));
}

void expectCleanExit(const RunResult& result) {
    EXPECT_EQ(result.exitCode, 0) << result.output;
    EXPECT_EQ(result.output.find("validation"), std::string::npos) << result.output;
}

// `lightwarp view --validation ARGUMENTS --script DIR/script.txt`, its output in DIR/log.txt,
// to a clean exit (expectCleanExit).
void runScript(const fs::path& dir, const std::string& arguments) {
    FILE* viewer = startViewer("", "--validation " + arguments + " --script " + (dir / "script.txt").string(), dir / "log.txt");
    ASSERT_NE(viewer, nullptr);
    expectCleanExit(finish(viewer, dir / "log.txt"));
}

// `lightwarp render --validation ARGUMENTS --out OUT`, headless: what the viewer's image area
// must show of the same view.
ImageRGBA32F renderHeadless(const std::string& arguments, const fs::path& out) {
    const fs::path log = out.string() + ".log";
    const std::string command = std::string(LIGHTWARP_CLI) + " render --validation " + arguments + " --out " + out.string() +
                                " > " + log.string() + " 2>&1";
    const int status = std::system(command.c_str());
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << readText(log);
    return loadImageRGBA32F(out);
}

// One line and exit 1, before any window: no display, a bad script, a bad option.
TEST(View, NoDisplayAndBadInputAreOneLineErrors) {
    const fs::path dir = test::makeTempDir("view_errors");
    std::ofstream(dir / "bad_script.txt") << "at 1 screenshot a.png\nat 2 frobnicate\n";
    std::ofstream(dir / "backwards.txt") << "at 5 quit\nat 2 quit\n";
    std::ofstream(dir / "one_side.txt") << "at 1 split cavity\n";
    struct Case {
        std::string environment, arguments, mentions;
    };
    const std::vector<Case> cases = {
        {"env -u DISPLAY -u WAYLAND_DISPLAY", "view", "no display"},
        {"", "view --script " + (dir / "bad_script.txt").string(), "bad_script.txt:2: unknown command 'frobnicate'"},
        {"", "view --script " + (dir / "backwards.txt").string(), "backwards.txt:2: frames must not decrease"},
        {"", "view --script " + (dir / "one_side.txt").string(), "one_side.txt:1: 'split' takes 0 or 2 arguments"},
        {"", "view --techniques cavity", "unknown option '--techniques'"},
        {"", "view --screenshot a.png", "--screenshot needs --frames"},
        {"", "view --frames 2 --screenshot a.exr", "a.exr: unsupported extension"},
        {"", "view --frames 0", "--frames needs a positive integer"},
    };
    for (const auto& [environment, arguments, mentions] : cases) {
        const std::string command =
            environment + " " + LIGHTWARP_CLI + " " + arguments + " > " + (dir / "log.txt").string() + " 2>&1";
        const int status = std::system(command.c_str());
        const std::string output = readText(dir / "log.txt");
        EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1) << arguments << ": " << output;
        EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << arguments << ": " << output;
        EXPECT_NE(output.find(mentions), std::string::npos) << arguments << ": " << output;
    }
}

TEST(View, ScriptedOrbitParameterSplitResizeAndUi) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_script");
    auto at = [&](const char* name) { return (dir / name).string(); };
    std::ofstream(dir / "script.txt") << "at 2 screenshot " << at("a.png") << "\n"
                                      << "at 3 screenshot " << at("still.png") << "\n"
                                      << "at 4 drag left 160 120 230 100   # orbit\n"
                                      << "at 6 screenshot " << at("orbit.png") << "\n"
                                      << "at 7 set tonemap.exposure=2   # the final image's exposure\n"
                                      << "at 8 set unwarped_tonemap.exposure=2   # every panel's\n"
                                      << "at 9 screenshot " << at("brighter.png") << "\n"
                                      << "at 10 key S                      # split view\n"
                                      << "at 12 screenshot " << at("split.png") << "\n"
                                      << "at 13 resize 400 300\n"
                                      << "at 16 screenshot " << at("resized.png") << "\n"
                                      << "at 17 key U                      # panels on\n"
                                      << "at 19 screenshot " << at("ui.png") << "\n"
                                      << "at 20 quit\n";
    const auto start = std::chrono::steady_clock::now();
    FILE* viewer = startViewer("", "--validation --no-ui --width 320 --height 240 --script " + at("script.txt"), dir / "log.txt");
    ASSERT_NE(viewer, nullptr);
    const RunResult result = finish(viewer, dir / "log.txt");
    std::printf("viewer run: %.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    expectCleanExit(result);
    const ImageRGBA32F a = loadImageRGBA32F(at("a.png")), still = loadImageRGBA32F(at("still.png"));
    const ImageRGBA32F orbit = loadImageRGBA32F(at("orbit.png")), brighter = loadImageRGBA32F(at("brighter.png"));
    const ImageRGBA32F split = loadImageRGBA32F(at("split.png")), resized = loadImageRGBA32F(at("resized.png"));
    const ImageRGBA32F ui = loadImageRGBA32F(at("ui.png"));
    ASSERT_EQ(a.width, 320u);
    ASSERT_EQ(a.height, 240u);

    // Not blank: a model in front of a sky, not one colour.
    EXPECT_GT(stddevLuminance(a), 0.03);
    // A still camera only refines the accumulation; the orbit moves the picture far more.
    const double stillChange = meanDifference(a, still, whole(a));
    const double orbitChange = meanDifference(still, orbit, whole(a));
    EXPECT_LT(stillChange, 0.01);
    EXPECT_GT(orbitChange, 0.03);
    EXPECT_GT(orbitChange, 5 * stillChange);
    // +2 EV of exposure compensation on the final ToneMap brightens the final image (and on the
    // unwarped image's, whose EV every panel of the split takes).
    EXPECT_GT(meanLuminance(brighter, whole(a)), meanLuminance(orbit, whole(a)) + 0.05);
    // Split: warped (the final image) right of the divider, unwarped (at the same EV) left.
    // The divider line and labels are left out.
    const Region left{0, 0, 150, 190}, right{170, 0, 320, 190};
    const double rightChange = meanDifference(split, brighter, right);
    const double leftChange = meanDifference(split, brighter, left);
    std::printf("mean differences: still %.4f, orbit %.4f, split right %.4f, split left %.4f\n", stillChange, orbitChange,
                rightChange, leftChange);
    // The split's sides take the unwarped image's exposure, the final image its own (metered
    // on the warped image), so the right side differs from the final image by that metering
    // (0.006 here) and the left side by it and by the warp (0.011); the split's sides against
    // `render --techniques` panels, exactly: SplitBetweenTwoTechniquesShowsTheirRenderedPanels.
    EXPECT_LT(rightChange, 0.01);
    EXPECT_GT(leftChange, 1.3 * rightChange);
    // The swapchain and the graph follow the window.
    EXPECT_EQ(resized.width, 400u);
    EXPECT_EQ(resized.height, 300u);
    EXPECT_GT(stddevLuminance(resized), 0.03);
    // The panel shows in the window's left strip (ThePanelIsDockedBesideTheImage: where the
    // image goes then).
    EXPECT_GT(meanDifference(ui, resized, {10, 10, 150, 100}), 0.05);
}

// In the default graph the split's unwarped side takes the warped node's shading parameters as
// they change (a fair comparison), except those set on it explicitly, which stay.
TEST(View, TheUnwarpedSideFollowsLiveShadingChangesButNotItsOwn) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_follow");
    auto at = [&](const char* name) { return (dir / name).string(); };
    std::ofstream(dir / "script.txt") << "at 1 key S\n"
                                      << "at 4 screenshot " << at("lambert.png") << "\n"
                                      << "at 5 set lighting.material=mirror\n"
                                      << "at 8 screenshot " << at("mirror.png") << "\n"
                                      << "at 9 set unwarped.material=lambert\n"
                                      << "at 12 screenshot " << at("pinned.png") << "\n"
                                      << "at 13 set lighting.material=toon\n"
                                      << "at 16 screenshot " << at("toon.png") << "\n"
                                      << "at 17 quit\n";
    ASSERT_NO_FATAL_FAILURE(runScript(dir, "--no-ui --width 320 --height 240"));
    const ImageRGBA32F lambert = loadImageRGBA32F(at("lambert.png")), mirror = loadImageRGBA32F(at("mirror.png"));
    const ImageRGBA32F pinned = loadImageRGBA32F(at("pinned.png")), toon = loadImageRGBA32F(at("toon.png"));
    const Region left{0, 0, 150, 190}, right{170, 0, 320, 190};
    const double followed = meanDifference(lambert, mirror, left), back = meanDifference(lambert, pinned, left);
    const double kept = meanDifference(pinned, toon, left), warpedMoved = meanDifference(pinned, toon, right);
    std::printf("left: lambert -> mirror %.4f, pinned lambert %.4f, pinned under toon %.4f; right under toon %.4f\n", followed,
                back, kept, warpedMoved);
    EXPECT_GT(followed, 0.03) << "the unwarped side kept its material";
    EXPECT_LT(back, 0.01);
    EXPECT_LT(kept, 0.01) << "a parameter set on the unwarped node was overwritten";
    // The warped side at the pinned unwarped image's exposure: toon moves it less than its
    // own metering did (0.02 here), but well above a still camera's noise.
    EXPECT_GT(warpedMoved, 0.01);
}

// The split between two techniques of the registry: each side is that technique's panel of
// `render --techniques` at the same camera and size (both at the unwarped image's exposure),
// not the default pair's.
TEST(View, SplitBetweenTwoTechniquesShowsTheirRenderedPanels) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_split_techniques");
    auto at = [&](const char* name) { return (dir / name).string(); };
    std::ofstream(dir / "script.txt") << "at 1 split cavity radiance_scaling\n"
                                      << "at 6 screenshot " << at("split.png") << "\n"
                                      << "at 7 quit\n";
    ASSERT_NO_FATAL_FAILURE(runScript(dir, "--no-ui --width 320 --height 240"));
    const ImageRGBA32F split = loadImageRGBA32F(at("split.png"));
    const ImageRGBA32F panels = renderHeadless(
        "--techniques cavity,radiance_scaling,unwarped,warped --width 320 --height 240 --frames 6", dir / "panels.png");
    ASSERT_EQ(split.width, 320u);
    ASSERT_EQ(panels.width, 4 * 320u);
    // Either side of the divider (at 160), less the line, render's labels at the top and the
    // viewer's at the bottom.
    const Region left{0, 20, 150, 190}, right{170, 20, 320, 190};
    const auto panel = [&](uint32_t index, Region side) {
        return meanDifferenceAt(split, side, panels, index * 320 + side.x0, side.y0);
    };
    const double cavity = panel(0, left), unwarped = panel(2, left), leftToScaling = panel(1, left);
    const double scaling = panel(1, right), warped = panel(3, right), rightToCavity = panel(0, right);
    std::printf(
        "left to cavity %.4f (unwarped %.4f, radiance_scaling %.4f), right to radiance_scaling %.4f (warped %.4f, "
        "cavity %.4f)\n",
        cavity, unwarped, leftToScaling, scaling, warped, rightToCavity);
    // Cavity changes the unwarped image only at creases and ridges: 0.01 on average here.
    EXPECT_LT(cavity, 0.002);
    EXPECT_LT(scaling, 0.002);
    EXPECT_GT(unwarped, std::max(0.005, 3 * cavity)) << "the left side shows the unwarped image";
    // Radiance scaling, like the cavity, changes the unwarped image a little (0.005-0.01 here):
    // each side is its own technique's panel to 0.0000, at least 0.002 from every other.
    EXPECT_GT(warped, std::max(0.002, 3 * scaling)) << "the right side shows the warped image";
    EXPECT_GT(leftToScaling, std::max(0.002, 3 * cavity)) << "the sides are swapped";
    EXPECT_GT(rightToCavity, std::max(0.002, 3 * scaling)) << "the sides are swapped";
}

// The strengths reported by `auto warped strength S (...)` lines, in order.
std::vector<double> autoStrengths(const std::string& log) {
    std::vector<double> strengths;
    const std::string marker = "auto warped strength ";
    for (size_t at = log.find(marker); at != std::string::npos; at = log.find(marker, at + 1))
        strengths.push_back(std::stod(log.substr(at + marker.size())));
    return strengths;
}

// `lighting.strength=auto` in the viewer: chosen once the camera rests, as `render --frames 4`
// chooses it for the same view, and kept while nothing changes (no flicker); a drag makes a new
// view, chosen again once it rests; a value set by hand ends the auto, and `auto` set again
// chooses anew.
TEST(View, AutoStrengthIsChosenAtRestAsRenderChoosesIt) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_auto");
    std::ofstream(dir / "script.txt") << "at 8 drag left 100 100 160 100\n"
                                      << "at 14 set lighting.strength=0.5\n"
                                      << "at 18 set lighting.strength=auto\n"
                                      << "at 24 quit\n";
    ASSERT_NO_FATAL_FAILURE(runScript(dir, "--no-ui --width 320 --height 240 --set lighting.strength=auto"));
    const std::vector<double> viewer = autoStrengths(readText(dir / "log.txt"));
    renderHeadless("--width 320 --height 240 --frames 4 --set lighting.strength=auto", dir / "render.png");
    const std::vector<double> render = autoStrengths(readText(dir / "render.png.log"));
    ASSERT_EQ(render.size(), 1u) << readText(dir / "render.png.log");
    ASSERT_EQ(viewer.size(), 3u) << "at rest, after the drag, after auto again: " << readText(dir / "log.txt");
    EXPECT_NEAR(viewer[0], render[0], 1e-3) << "the viewer's search is render's";
    EXPECT_GT(std::abs(viewer[1] - viewer[0]), 1e-3) << "the orbited view has a strength of its own";
    EXPECT_NEAR(viewer[2], viewer[1], 1e-3) << "the same view, the same choice";
}

// Techniques the split cannot show: an unknown name ends the script with the registry's
// names; a graph of the user's keeps unwarped | final and says it cannot pick techniques.
TEST(View, SplitTechniqueErrorsNameTheProblem) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_split_errors");
    auto at = [&](const char* name) { return (dir / name).string(); };
    ASSERT_EQ(std::system((std::string(LIGHTWARP_CLI) + " graph --save " + at("graph.json")).c_str()), 0);
    // Each ends with a quit: a split that wrongly succeeds ends the run with exit 0.
    std::ofstream(dir / "unknown.txt") << "at 1 split cavity toon\nat 2 quit\n";
    std::ofstream(dir / "own_graph.txt") << "at 1 split\n"
                                         << "at 3 split cavity warped\n"
                                         << "at 4 quit\n";
    struct Case {
        std::string arguments, mentions;
    };
    const std::vector<Case> cases = {
        {"--script " + at("unknown.txt"),
         "script line 1: split: unknown technique 'toon' in 'cavity,toon' (known: unwarped, warped, radiance_scaling"},
        {"--graph " + at("graph.json") + " --script " + at("own_graph.txt"),
         "script line 2: split cavity warped: picking the split's techniques needs the built-in graph"},
    };
    for (const auto& [arguments, mentions] : cases) {
        FILE* viewer = startViewer("", "--validation --no-ui --width 160 --height 120 " + arguments, dir / "log.txt");
        ASSERT_NE(viewer, nullptr);
        const RunResult result = finish(viewer, dir / "log.txt");
        // Not 0; 1 from the viewer, but xvfb-run turns it into 5 when its own clean-up of a
        // run that ended this fast fails ("problem while cleaning up temporary directory",
        // seen twice in about ten runs on this machine).
        EXPECT_NE(result.exitCode, 0) << result.output;
        EXPECT_NE(result.output.find(mentions), std::string::npos) << result.output;
    }
}

// The panel is docked in the window's left strip and the image takes the rest, rendered at
// that area's size: the area holds exactly the headless render of that size (the model framed
// for it), a drag in the panel's strip does not orbit, and hiding the panel gives the whole
// window back to the image.
TEST(View, ThePanelIsDockedBesideTheImage) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_docked");
    auto at = [&](const char* name) { return (dir / name).string(); };
    std::ofstream(dir / "script.txt") << "at 3 screenshot " << at("docked.png") << "\n"
                                      << "at 4 drag left 100 150 180 130   # in the panel's strip\n"
                                      << "at 6 screenshot " << at("dragged.png") << "\n"
                                      << "at 7 key U\n"
                                      << "at 10 screenshot " << at("hidden.png") << "\n"
                                      << "at 11 quit\n";
    ASSERT_NO_FATAL_FAILURE(runScript(dir, "--width 480 --height 300"));
    const ImageRGBA32F docked = loadImageRGBA32F(at("docked.png")), dragged = loadImageRGBA32F(at("dragged.png"));
    const ImageRGBA32F hidden = loadImageRGBA32F(at("hidden.png"));
    // The panel takes 45 % of a 480-pixel window: 216 pixels. The final image is `render`'s.
    constexpr uint32_t kPanel = 216;
    const ImageRGBA32F beside =
        renderHeadless("--width " + std::to_string(480 - kPanel) + " --height 300 --frames 4", dir / "beside.png");
    const ImageRGBA32F whole = renderHeadless("--width 480 --height 300 --frames 4", dir / "whole.png");
    ASSERT_EQ(docked.width, 480u);
    ASSERT_EQ(beside.width, 480 - kPanel);
    // Less the top rows, the status line at the bottom and the panel's border.
    const Region area{kPanel + 2, 24, 480, 250}, window{0, 24, 480, 250};
    const double areaToBeside = meanDifferenceAt(docked, area, beside, 2, area.y0);
    const double panelDrag = meanDifferenceAt(docked, area, dragged, area.x0, area.y0);
    const double hiddenToWhole = meanDifference(hidden, whole, window);
    const double hiddenToDocked = meanDifference(hidden, docked, window);
    std::printf(
        "image area to the %u-wide render %.4f; after a drag in the panel %.4f; hidden to the 480-wide render %.4f "
        "(to the docked window %.4f)\n",
        480 - kPanel, areaToBeside, panelDrag, hiddenToWhole, hiddenToDocked);
    EXPECT_LT(areaToBeside, 0.005) << "the image area does not hold the image rendered at its size";
    EXPECT_LT(panelDrag, 0.01) << "a drag in the panel's strip moved the camera";
    EXPECT_LT(hiddenToWhole, 0.01) << "with the panel hidden the image does not fill the window";
    EXPECT_GT(hiddenToDocked, 0.05);
}

// The keys that write files, and a bad file dropped onto the window.
TEST(View, KeysWriteGraphReportScreenshotAndABadDropKeepsTheScene) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_keys");
    std::ofstream(dir / "bad.glb") << "not a binary glTF";
    std::ofstream(dir / "script.txt") << "at 1 set tonemap.exposure=1.5\n"
                                      << "at 3 screenshot before.png\n"
                                      << "at 4 drop bad.glb\n"
                                      << "at 6 screenshot after.png\n"
                                      << "at 7 key ctrl+s\n"
                                      << "at 8 key T\n"
                                      << "at 9 key P\n"
                                      << "at 10 key H\n"
                                      << "at 12 screenshot help.png\n"
                                      << "at 13 key H\n"
                                      << "at 13 view gbuffer.normal\n"
                                      << "at 15 screenshot normal.png\n"
                                      << "at 16 scroll 3\n"
                                      << "at 18 screenshot zoomed.png\n"
                                      << "at 19 quit\n";
    // In the folder: the P key writes lightwarp_view_N.* into the working directory.
    FILE* viewer = startViewer("cd " + dir.string() + " &&",
                               "--validation --no-ui --width 200 --height 150 --save-graph graph.json --report "
                               "report.json --report-frames 3 --script script.txt",
                               dir / "log.txt");
    ASSERT_NE(viewer, nullptr);
    const RunResult result = finish(viewer, dir / "log.txt");
    expectCleanExit(result);

    // The drop's one-line error names the file; the last good scene keeps running.
    EXPECT_NE(result.output.find("bad.glb"), std::string::npos) << result.output;
    const ImageRGBA32F before = loadImageRGBA32F(dir / "before.png"), after = loadImageRGBA32F(dir / "after.png");
    EXPECT_GT(stddevLuminance(before), 0.03);
    EXPECT_LT(meanDifference(before, after, whole(before)), 0.01);

    // The saved graph has the edit and only the graph's own output (not those of the view).
    const nlohmann::json graph = nlohmann::json::parse(readText(dir / "graph.json"));
    bool sawExposure = false;
    for (const auto& node : graph.at("nodes"))
        if (node.at("name") == "tonemap") sawExposure = node.at("params").at("exposure").get<double>() == 1.5;
    EXPECT_TRUE(sawExposure) << graph.dump(2);
    EXPECT_EQ(graph.at("outputs"), nlohmann::json::array({"tonemap.color"})) << graph.dump(2);

    // The report: the last 3 frames, every pass with a time.
    const nlohmann::json report = nlohmann::json::parse(readText(dir / "report.json"));
    EXPECT_EQ(report.at("frame_count"), 3);
    EXPECT_EQ(report.at("resolution"), nlohmann::json::array({200, 150}));
    EXPECT_GE(report.at("passes").size(), 5u);

    // The screenshot key: the presented image and the linear image before the tone map.
    const ImageRGBA32F png = loadImageRGBA32F(dir / "lightwarp_view_0.png");
    const ImageRGBA32F exr = loadImageRGBA32F(dir / "lightwarp_view_0.exr");
    EXPECT_EQ(png.width, 200u);
    EXPECT_EQ(exr.width, 200u);
    EXPECT_EQ(exr.height, 150u);
    EXPECT_GT(stddevLuminance(exr), 0.0);

    // H shows the help over the middle; a graph image picked by name replaces the final one;
    // the wheel zooms.
    const ImageRGBA32F help = loadImageRGBA32F(dir / "help.png"), normal = loadImageRGBA32F(dir / "normal.png");
    const ImageRGBA32F zoomed = loadImageRGBA32F(dir / "zoomed.png");
    EXPECT_GT(meanDifference(help, after, {60, 50, 140, 90}), 0.05);
    EXPECT_GT(meanDifference(normal, after, whole(after)), 0.05);
    EXPECT_GT(stddevLuminance(normal), 0.03);
    EXPECT_GT(meanDifference(zoomed, normal, whole(after)), 0.03);
}

// Scans dropped onto the window replace the model, whatever their format.
TEST(View, DroppedMeshFilesReplaceTheModel) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_drop_mesh");
    std::ofstream(dir / "tetra.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                        "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
                                        "1 1 1\n-1 -1 1\n-1 1 -1\n1 -1 -1\n3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n";
    std::ofstream(dir / "tetra.obj") << "v 1 1 1\nv -1 -1 1\nv -1 1 -1\nv 1 -1 -1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
    std::ofstream(dir / "script.txt") << "at 2 screenshot before.png\n"
                                      << "at 3 drop tetra.ply\n"
                                      << "at 5 screenshot ply.png\n"
                                      << "at 6 drop tetra.obj\n"
                                      << "at 8 screenshot obj.png\n"
                                      << "at 9 quit\n";
    FILE* viewer =
        startViewer("cd " + dir.string() + " &&",
                    "--validation --no-ui --width 200 --height 150 --model sphere --script script.txt", dir / "log.txt");
    ASSERT_NE(viewer, nullptr);
    const RunResult result = finish(viewer, dir / "log.txt");
    expectCleanExit(result);
    const ImageRGBA32F before = loadImageRGBA32F(dir / "before.png"), ply = loadImageRGBA32F(dir / "ply.png"),
                       obj = loadImageRGBA32F(dir / "obj.png");
    EXPECT_GT(meanDifference(before, ply, whole(before)), 0.01) << "the sphere is still shown";
    // The same tetrahedron from either file (both get the same computed normals).
    EXPECT_LT(meanDifference(ply, obj, whole(ply)), 1e-3);
}

// Rewrites a copy of tone_map.comp while the viewer runs: a compile error is reported with
// its file and line and the last good image stays; the fixed shader (inverted colours) runs.
TEST(View, ShaderHotReloadKeepsTheLastGoodPipeline) {
    REQUIRE_XVFB();
    const fs::path dir = test::makeTempDir("view_reload");
    const fs::path shaders = dir / "shaders";
    fs::copy(test::sourceDir() / "shaders", shaders, fs::copy_options::recursive);
    const fs::path toneMap = shaders / "tone_map.comp";
    const std::string original = readText(toneMap);
    const std::string store = "imageStore(display, p, vec4(";
    ASSERT_NE(original.find(store), std::string::npos);
    int storeLine = 1;
    for (size_t i = 0; i < original.find(store); ++i) storeLine += original[i] == '\n';

    auto at = [&](const char* name) { return (dir / name).string(); };
    std::ofstream(dir / "script.txt") << "at 2 screenshot " << at("good.png") << "\n"
                                      << "at 3 await-reload\n"
                                      << "at 4 screenshot " << at("broken.png") << "\n"
                                      << "at 5 await-reload\n"
                                      << "at 8 screenshot " << at("fixed.png") << "\n"
                                      << "at 9 quit\n";
    const std::string environment =
        "LIGHTWARP_SHADER_PATH=" + shaders.string() + " LIGHTWARP_SHADER_CACHE=" + (dir / "cache").string();
    FILE* viewer =
        startViewer(environment, "--validation --no-ui --width 200 --height 150 --script " + at("script.txt"), dir / "log.txt");
    ASSERT_NE(viewer, nullptr);
    auto waitFor = [](const fs::path& file) {
        for (int i = 0; i < 1200 && !fs::exists(file); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        return fs::exists(file);
    };
    auto rewrite = [&](const std::string& text) {
        const fs::path temporary = shaders / "tone_map.comp.new";
        std::ofstream(temporary) << text;
        fs::rename(temporary, toneMap);  // whole, never half-written
    };
    std::string broken = original;
    broken.replace(broken.find(store), store.size(), "imageStore(display, p, vec4(undefined_symbol + ");
    std::string inverted = original;
    inverted.replace(inverted.find(store), store.size(), store + "vec3(1.0) - ");
    const bool sawGood = waitFor(at("good.png"));
    if (sawGood) rewrite(broken);
    const bool sawBroken = sawGood && waitFor(at("broken.png"));
    if (sawBroken) rewrite(inverted);
    const RunResult result = finish(viewer, dir / "log.txt");
    ASSERT_TRUE(sawGood && sawBroken) << result.output;
    expectCleanExit(result);
    EXPECT_NE(result.output.find("tone_map.comp:" + std::to_string(storeLine) + ":"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("shaders reloaded"), std::string::npos) << result.output;

    const ImageRGBA32F good = loadImageRGBA32F(at("good.png")), kept = loadImageRGBA32F(at("broken.png"));
    const ImageRGBA32F fixed = loadImageRGBA32F(at("fixed.png"));
    std::printf("mean differences to the good image: kept %.4f, fixed %.4f (inverted: %.4f)\n",
                meanDifference(good, kept, whole(good)), meanDifference(good, fixed, whole(good)),
                meanInvertedDifference(good, fixed, whole(good)));
    EXPECT_LT(meanDifference(good, kept, whole(good)), 0.01);
    // The fixed shader runs: display bytes 1 - those of the good image, up to noise.
    EXPECT_GT(meanDifference(good, fixed, whole(good)), 0.2);
    EXPECT_LT(meanInvertedDifference(good, fixed, whole(good)), 0.03);
}

}  // namespace
}  // namespace lw
