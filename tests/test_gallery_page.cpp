// The page of `lightwarp gallery` in a real browser, Debian's chromium, headless: it loads with
// no console message and no error recorded on the page, lists the model that failed to load,
// shows at 1:1 the unwarped picture left of a row's slider and the chosen technique's right of
// it (screenshots against the PNGs written), and sorts its rows by a header's measure in the
// order of the values the program printed.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "lightwarp/image_io.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

bool haveChromium() { return std::system("command -v chromium > /dev/null 2>&1") == 0; }

// CI installs chromium (scripts/setup.sh): there its absence is a failure, on a dev machine a skip.
#define REQUIRE_CHROMIUM()                                                                     \
    do {                                                                                       \
        if (haveChromium()) break;                                                             \
        if (std::getenv("CI")) FAIL() << "chromium is missing (scripts/setup.sh installs it)"; \
        GTEST_SKIP() << "chromium is missing: apt-get install chromium";                       \
    } while (0)

std::string readText(const fs::path& file) {
    std::ifstream in(file);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

constexpr uint32_t kWidth = 64, kHeight = 48;

// One gallery for every test: bumpy first (its Lambert row is the page's first), a model that
// does not load, the sphere.
struct Gallery {
    fs::path dir;
    std::string output;  // the program's stdout and stderr
    int exitCode = -1;
};
const Gallery& gallery() {
    static const Gallery rendered = [] {
        Gallery g;
        g.dir = test::makeTempDir("lightwarp-gallery-page") / "site";
        const fs::path log = g.dir.parent_path() / "gallery.txt";
        const std::string command = std::string(LIGHTWARP_CLI) + " gallery --validation --width " + std::to_string(kWidth) +
                                    " --height " + std::to_string(kHeight) +
                                    " --models bumpy --models nosuch.glb --models sphere"
                                    " --techniques unwarped,warped,cavity,curvature --out " +
                                    g.dir.string() + " > " + log.string() + " 2>&1";
        const int status = std::system(command.c_str());
        g.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        g.output = readText(log);
        return g;
    }();
    return rendered;
}

#define REQUIRE_GALLERY()                                                                                   \
    do {                                                                                                    \
        ASSERT_EQ(gallery().exitCode, 0) << gallery().output;                                               \
        ASSERT_EQ(gallery().output.find("lightwarp: validation: "), std::string::npos) << gallery().output; \
    } while (0)

struct BrowserRun {
    std::string stdoutText;
    std::vector<std::string> consoleMessages;  // the page's console lines of chromium's log
};

// Headless chromium on `url` with `arguments` (--dump-dom, --screenshot=...). Its log on stderr
// holds GPU, D-Bus and other noise besides the page's console: only the console lines are kept.
BrowserRun chromium(const std::string& arguments, const std::string& url) {
    static int runs = 0;
    const fs::path base = gallery().dir.parent_path() / ("chromium" + std::to_string(runs++));
    const std::string command =
        "timeout 120 chromium --headless --no-sandbox --disable-gpu --enable-logging=stderr --v=0 "
        "--user-data-dir=" +
        (base.string() + "-profile") + " --force-device-scale-factor=1 --force-color-profile=srgb --hide-scrollbars " +
        arguments + " '" + url + "' > " + base.string() + ".out 2> " + base.string() + ".err";
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command << "\n" << readText(base.string() + ".err");
    BrowserRun run{readText(base.string() + ".out"), {}};
    std::istringstream log(readText(base.string() + ".err"));
    for (std::string line; std::getline(log, line);)
        if (line.find(":CONSOLE") != std::string::npos) run.consoleMessages.push_back(line);
    return run;
}

std::string pageUrl(const std::string& hash, const std::string& page = "index.html") {
    return "file://" + (gallery().dir / page).string() + hash;
}

// The page as the browser left it: its console silent, nothing in its error paragraph.
std::string dumpDom(const std::string& url) {
    const BrowserRun run = chromium("--dump-dom", url);
    for (const std::string& message : run.consoleMessages) ADD_FAILURE() << url << ": console: " << message;
    std::smatch errors;
    EXPECT_TRUE(std::regex_search(run.stdoutText, errors, std::regex(R"re(<p id="page-errors"([^>]*)>([^<]*)</p>)re")))
        << run.stdoutText;
    if (!errors.empty()) {
        EXPECT_EQ(errors[2].str(), "") << url;
        EXPECT_NE(errors[1].str().find("hidden"), std::string::npos) << url;
    }
    return run.stdoutText;
}

ImageRGBA32F screenshot(const std::string& hash) {
    static int shots = 0;
    const fs::path file = gallery().dir.parent_path() / ("shot" + std::to_string(shots++) + ".png");
    const BrowserRun run = chromium("--window-size=1200,900 --screenshot=" + file.string(), pageUrl(hash));
    for (const std::string& message : run.consoleMessages) ADD_FAILURE() << hash << ": console: " << message;
    return loadImageRGBA32F(file);
}

// Mean absolute difference, over RGB, of the columns [x0, x1) of `picture` and the same pixels
// of `shot` with the picture's top left at (left, top).
double difference(const ImageRGBA32F& shot, uint32_t left, uint32_t top, const ImageRGBA32F& picture, uint32_t x0, uint32_t x1) {
    double sum = 0.0;
    for (uint32_t y = 0; y < picture.height; ++y)
        for (uint32_t x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c)
                sum += std::abs(shot.texels[((size_t(top) + y) * shot.width + left + x) * 4 + c] -
                                picture.texels[(size_t(y) * picture.width + x) * 4 + c]);
    return sum / (3.0 * picture.height * (x1 - x0));
}

// Where `picture` appears at 1:1 in `shot` (every pixel within 0.02 in linear units), if anywhere.
std::optional<std::pair<uint32_t, uint32_t>> find(const ImageRGBA32F& shot, const ImageRGBA32F& picture) {
    for (uint32_t top = 0; top + picture.height <= shot.height; ++top)
        for (uint32_t left = 0; left + picture.width <= shot.width; ++left) {
            bool same = true;
            for (uint32_t y = 0; y < picture.height && same; ++y)
                for (uint32_t x = 0; x < picture.width * 4 && same; ++x)
                    same = x % 4 == 3 || std::abs(shot.texels[((size_t(top) + y) * shot.width + left) * 4 + x] -
                                                  picture.texels[size_t(y) * picture.width * 4 + x]) < 0.02f;
            if (same) return std::pair{left, top};
        }
    return std::nullopt;
}

// Every file the page names (links and pictures) exists, every file written is on the page,
// and the model that did not load is listed with its error.
TEST(GalleryPage, LoadsCleanlyNamesEveryPictureAndListsTheFailedModel) {
    REQUIRE_CHROMIUM();
    REQUIRE_GALLERY();
    const std::string dom = dumpDom(pageUrl(""));
    std::set<std::string> named;
    const std::regex reference(R"re((?:src|href)="([^"#]+)")re");
    for (auto it = std::sregex_iterator(dom.begin(), dom.end(), reference); it != std::sregex_iterator(); ++it)
        named.insert((*it)[1].str());
    std::set<std::string> written;
    for (const auto& entry : fs::directory_iterator(gallery().dir))
        if (entry.path().filename() != "index.html") written.insert(entry.path().filename().string());
    EXPECT_EQ(named, written);
    // 2 models x 4 looks x (4 techniques + the side by side).
    EXPECT_EQ(written.size(), 2u * 4 * 5);
    for (const char* picture : {"bumpy_toon_cavity.png", "sphere_glossy_warped.png", "bumpy_mirror.png"})
        EXPECT_TRUE(written.count(picture)) << picture;
    EXPECT_TRUE(std::regex_search(dom, std::regex(R"re(<th>nosuch\.glb</th><td class="error"[^>]*>failed: [^<]*nosuch)re")))
        << dom;
    // A cell's measures per measured technique and look, none for unwarped and curvature.
    const std::regex measures(R"(contrast r2 ×[0-9.]+ r5 ×[0-9.]+, luminance ×[0-9.]+)");
    EXPECT_EQ(std::distance(std::sregex_iterator(dom.begin(), dom.end(), measures), std::sregex_iterator()), 2 * 4 * 2);
}

// The hash sets every row's technique and slider: at 0 % the comparer of the first row (bumpy,
// Lambert) is the technique's picture, at 100 % the unwarped one, at 50 % unwarped left and
// the technique right, pixel for pixel the PNGs the gallery wrote.
TEST(GalleryPage, TheSliderShowsUnwarpedLeftOfItAndTheTechniqueRightOfIt) {
    REQUIRE_CHROMIUM();
    REQUIRE_GALLERY();
    const auto picture = [](const char* technique) {
        return loadImageRGBA32F(gallery().dir / (std::string("bumpy_lambert_") + technique + ".png"));
    };
    const ImageRGBA32F unwarped = picture("unwarped"), warped = picture("warped"), cavity = picture("cavity");
    ASSERT_EQ(unwarped.width, kWidth);
    const uint32_t half = kWidth / 2;
    // The pictures differ on both sides of the split, or the screenshots could not tell them apart.
    for (const ImageRGBA32F* other : {&warped, &cavity})
        for (const auto& [x0, x1] : {std::pair{0u, half}, std::pair{half, kWidth}})
            ASSERT_GT(difference(unwarped, 0, 0, *other, x0, x1), 0.01);

    const ImageRGBA32F allWarped = screenshot("#technique=warped&split=0");
    const auto at = find(allWarped, warped);
    ASSERT_TRUE(at) << "the warped picture at 1:1 in the screenshot";
    const auto [left, top] = *at;
    EXPECT_LT(difference(allWarped, left, top, warped, 0, kWidth), 0.002);

    const ImageRGBA32F allUnwarped = screenshot("#technique=warped&split=100");
    EXPECT_LT(difference(allUnwarped, left, top, unwarped, 0, kWidth), 0.002);
    EXPECT_GT(difference(allUnwarped, left, top, warped, 0, kWidth), 0.01);

    // A couple of columns either side of the split left out: the edge of the clip is not checked.
    const ImageRGBA32F halves = screenshot("#technique=cavity&split=50");
    EXPECT_LT(difference(halves, left, top, unwarped, 0, half - 2), 0.002);
    EXPECT_LT(difference(halves, left, top, cavity, half + 2, kWidth), 0.002);
    EXPECT_GT(difference(halves, left, top, cavity, 0, half - 2), 0.01);
    EXPECT_GT(difference(halves, left, top, unwarped, half + 2, kWidth), 0.01);
}

// A script added to a copy of the page clicks the warped r2 header twice (descending) and
// picks cavity for every row: the rows come in the order of the warped r2 ratios the program
// printed, the failed model last, every row compares cavity, and the hash says so.
TEST(GalleryPage, AHeaderClickSortsTheRowsByItsMeasure) {
    REQUIRE_CHROMIUM();
    REQUIRE_GALLERY();
    // "bumpy: lambert (warped/unwarped contrast r2 x1.266, ... | cavity/unwarped ...) glossy (...": the
    // program's own print of each row's warped r2.
    std::map<std::string, double> printed;
    const std::regex modelLine(R"((\w+): (.*))");
    const std::regex look(R"((\w+) \(warped/unwarped contrast r2 x([0-9.]+))");
    std::istringstream output(gallery().output);
    for (std::string line; std::getline(output, line);) {
        std::smatch model;
        if (!std::regex_match(line, model, modelLine)) continue;
        const std::string looks = model[2].str();
        for (auto it = std::sregex_iterator(looks.begin(), looks.end(), look); it != std::sregex_iterator(); ++it)
            printed[model[1].str() + "_" + (*it)[1].str()] = std::stod((*it)[2].str());
    }
    ASSERT_EQ(printed.size(), 8u) << gallery().output;

    std::string page = readText(gallery().dir / "index.html");
    const std::string script = R"(<script>
const r2 = document.querySelector('thead button[data-key="warped.r2"]');
r2.click();
r2.click();
const everyRow = document.getElementById('technique-every-row');
everyRow.value = 'cavity';
everyRow.dispatchEvent(new Event('change'));
document.body.dataset.hash = location.hash;
</script>
)";
    page.insert(page.rfind("</body>"), script);
    std::ofstream(gallery().dir / "scripted.html") << page;
    const std::string dom = dumpDom(pageUrl("", "scripted.html"));
    fs::remove(gallery().dir / "scripted.html");

    std::vector<std::string> rows;  // "bumpy_lambert", ..., "failed"
    const std::regex sideBySide(R"re(href="(\w+)\.png">side by side)re");
    const std::regex comparedPicture(R"re(<img class="technique" src="(\w+)\.png")re");
    for (size_t start = dom.find("<tr data-order="); start != std::string::npos; start = dom.find("<tr data-order=", start + 1)) {
        const std::string cells = dom.substr(start, dom.find("</tr>", start) - start);
        std::smatch name, compared;
        if (!std::regex_search(cells, name, sideBySide)) {
            EXPECT_NE(cells.find("failed: "), std::string::npos) << cells;
            rows.push_back("failed");
            continue;
        }
        rows.push_back(name[1].str());
        ASSERT_TRUE(std::regex_search(cells, compared, comparedPicture)) << cells;
        EXPECT_EQ(compared[1].str(), name[1].str() + "_cavity") << "the row's technique follows the page's select";
    }
    ASSERT_EQ(rows.size(), 9u) << dom;
    EXPECT_EQ(rows.back(), "failed") << "a row without the measure goes last";
    for (size_t i = 1; i + 1 < rows.size(); ++i)
        EXPECT_GE(printed.at(rows[i - 1]), printed.at(rows[i])) << rows[i - 1] << " before " << rows[i];
    EXPECT_NE(dom.find(R"(data-hash="#technique=cavity&amp;sort=-warped.r2")"), std::string::npos) << dom;
}

}  // namespace
}  // namespace lw
