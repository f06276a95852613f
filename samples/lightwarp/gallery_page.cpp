#include "gallery_page.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "lightwarp/atomic_file.hpp"
#include "sweep_report.hpp"

namespace lw::cli {
namespace {

std::string times(double ratio) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "&times;%.3f", ratio);
    return buffer;
}

// The sort keys of a technique's measures, with their header labels: "warped.r2" "r2", ...,
// "warped.luminance" "luminance"; the value of each, in the same order.
std::vector<std::pair<std::string, std::string>> measureKeys(const std::string& technique, const ImageComparison& measures) {
    std::vector<std::pair<std::string, std::string>> keys;
    for (const ContrastComparison& c : measures.contrast) {
        const std::string label = "r" + std::to_string(c.radius);
        keys.emplace_back(technique + "." + label, label);
    }
    keys.emplace_back(technique + ".luminance", "luminance");
    return keys;
}
std::vector<double> measureValues(const ImageComparison& measures) {
    std::vector<double> values;
    for (const ContrastComparison& c : measures.contrast) values.push_back(c.ratio);
    values.push_back(measures.luminanceRatio);
    return values;
}

// The measures of a technique's first measured picture, which names its sort keys; none for a
// technique that is not measured (or when no look was rendered).
const ImageComparison* firstMeasures(const GalleryPage& page, const std::string& technique) {
    for (const GalleryModel& model : page.models)
        for (const GalleryLook& look : model.looks)
            for (const GalleryPicture& picture : look.pictures)
                if (picture.technique == technique && picture.measures) return &*picture.measures;
    return nullptr;
}

// Records what goes wrong on the page on the page itself (a script error, a picture that does
// not load): capturing, as a failed <img> does not bubble.
constexpr const char* kErrorScript = R"(<script>
window.addEventListener('error', function (event) {
  const target = event.target;
  const text = target && target.tagName === 'IMG' ? 'missing picture ' + target.getAttribute('src')
                                                  : 'script error: ' + event.message + ' (line ' + event.lineno + ')';
  const errors = document.getElementById('page-errors');
  if (!errors) return;
  errors.hidden = false;
  errors.textContent += text + '\n';
}, true);
</script>
)";

constexpr const char* kStyle = R"(<style>
body { font-family: Helvetica, Arial, sans-serif; margin: 2em; }
table { border-collapse: collapse; }
td, th { border: 1px solid #ccc; padding: 4px; vertical-align: top; text-align: left; }
thead th { background: #f0f0f0; position: sticky; top: 0; z-index: 1; }
thead button { font: inherit; font-size: 85%; padding: 0 4px; cursor: pointer; }
.error { color: #b00; white-space: pre-line; }
.split { position: relative; }
.split img { position: absolute; left: 0; top: 0; display: block; }
.split-ends { display: flex; justify-content: space-between; font-size: 85%; color: #555; }
.compare input { display: block; margin: 4px 0; }
img.thumbnail { display: block; }
.measures { font-size: 85%; }
</style>
)";

// The slider, the selects and the sort buttons; the hash holds the view (galleryPageHtml).
constexpr const char* kPageScript = R"(<script>
(function () {
  const table = document.getElementById('gallery');
  const body = table.tBodies[0];
  const rows = Array.from(body.rows);
  const everyRow = document.getElementById('technique-every-row');
  let sortKey = '';
  let descending = false;

  function setSplit(row, percent) {
    const unwarped = row.querySelector('img.unwarped');
    if (!unwarped) return;
    row.querySelector('.compare input').value = percent;
    unwarped.style.clipPath = 'inset(0 ' + (100 - percent) + '% 0 0)';
  }
  function setTechnique(row, technique) {
    const select = row.querySelector('.compare select');
    const option = select && Array.from(select.options).find(function (o) { return o.value === technique; });
    if (!option) return;
    select.value = technique;
    row.querySelector('img.technique').src = option.dataset.src;
  }
  function measure(row) {
    const value = JSON.parse(row.dataset.measures || '{}')[sortKey];
    return value === undefined ? null : value;
  }
  // Rows without the measure (a model that failed to load) last; page order among equals.
  function sortRows() {
    const ordered = rows.slice();
    if (sortKey)
      ordered.sort(function (a, b) {
        const x = measure(a), y = measure(b);
        if (x === null || y === null) return (x === null) - (y === null);
        return descending ? y - x : x - y;
      });
    for (const row of ordered) body.appendChild(row);
    for (const button of table.querySelectorAll('thead button[data-key]'))
      button.textContent = button.dataset.label + (button.dataset.key === sortKey ? (descending ? ' \u25bc' : ' \u25b2') : '');
  }
  function writeHash() {
    let hash = '#technique=' + everyRow.value;
    if (sortKey) hash += '&sort=' + (descending ? '-' : '') + sortKey;
    history.replaceState(null, '', hash);
  }

  for (const row of rows) {
    const slider = row.querySelector('.compare input');
    if (!slider) continue;
    slider.addEventListener('input', function () { setSplit(row, Number(slider.value)); });
    const select = row.querySelector('.compare select');
    select.addEventListener('change', function () { setTechnique(row, select.value); });
  }
  everyRow.addEventListener('change', function () {
    for (const row of rows) setTechnique(row, everyRow.value);
    writeHash();
  });
  for (const button of table.querySelectorAll('thead button[data-key]'))
    button.addEventListener('click', function () {
      descending = button.dataset.key === sortKey && !descending;
      sortKey = button.dataset.key;
      sortRows();
      writeHash();
    });
  table.querySelector('thead button.page-order').addEventListener('click', function () {
    sortKey = '';
    sortRows();
    writeHash();
  });

  const view = new URLSearchParams(location.hash.slice(1));
  const technique = view.get('technique');
  if (technique && Array.from(everyRow.options).some(function (o) { return o.value === technique; })) {
    everyRow.value = technique;
    for (const row of rows) setTechnique(row, technique);
  }
  const split = Number(view.get('split') === null ? 50 : view.get('split'));
  for (const row of rows) setSplit(row, Math.min(100, Math.max(0, isNaN(split) ? 50 : split)));
  const sort = view.get('sort') || '';
  descending = sort.startsWith('-');
  sortKey = sort.replace(/^-/, '');
  if (sortKey && !table.querySelector('thead button[data-key="' + CSS.escape(sortKey) + '"]')) sortKey = '';
  sortRows();
})();
</script>
)";

}  // namespace

std::string galleryPageHtml(const GalleryPage& page) {
    const auto compared = [&](const std::string& technique) { return technique != "unwarped"; };
    std::ostringstream html;
    html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>lightwarp gallery</title>\n"
         << kErrorScript << kStyle
         << "</head><body>\n<p id=\"page-errors\" class=\"error\" hidden></p>\n<h1>lightwarp gallery</h1>\n<p>" << page.width
         << "x" << page.height << " pictures, " << page.frames << " frame(s), environment " << escapeXml(page.environment) << ", "
         << escapeXml(page.device) << ", rendered in ";
    html.precision(3);
    html << page.seconds
         << " s. Measures, technique / unwarped on the linear images before tone mapping (docs/reports.md): local "
            "contrast (standard deviation of log luminance in 5x5 and 11x11 windows, r2 and r5) and mean luminance; "
            "every picture but curvature's is tone mapped at the unwarped image's exposure.</p>\n"
         << (page.interrupted ? "<p class=\"error\">Interrupted: the models and looks rendered until then.</p>\n" : "")
         << "<p>Compare unwarped with <select id=\"technique-every-row\" aria-label=\"technique in every row\">";
    for (const std::string& technique : page.techniques)
        if (compared(technique)) html << "<option>" << escapeXml(technique) << "</option>";
    html << "</select> in every row (or choose in a row), at full size: unwarped left of the slider, the technique right "
            "of it. A picture opens at full size. Click a measure in a column's header to sort the rows by it (again: "
            "reversed), <i>model</i> for the page's order.</p>\n"
            "<table id=\"gallery\">\n<thead><tr><th><button class=\"page-order\">model</button></th><th>look</th>"
            "<th>unwarped | technique, 1:1</th>";
    for (const std::string& technique : page.techniques) {
        html << "<th>" << escapeXml(technique);
        if (const ImageComparison* measures = firstMeasures(page, technique)) {
            html << "<br>";
            for (const auto& [key, label] : measureKeys(technique, *measures))
                html << "<button data-key=\"" << escapeXml(key) << "\" data-label=\"" << label << "\">" << label << "</button>";
        }
        html << "</th>";
    }
    html << "</tr></thead>\n<tbody>\n";

    size_t order = 0;
    const std::string size = " width=\"" + std::to_string(page.width) + "\" height=\"" + std::to_string(page.height) + "\"";
    const std::string thumbnailSize = " width=\"" + std::to_string(std::max(1u, page.width / 2)) + "\" height=\"" +
                                      std::to_string(std::max(1u, page.height / 2)) + "\"";
    for (const GalleryModel& model : page.models) {
        const std::string name = escapeXml(model.name);
        if (!model.error.empty())
            html << "<tr data-order=\"" << order++ << "\"><th>" << name << "</th><td class=\"error\" colspan=\""
                 << page.techniques.size() + 2 << "\">failed: " << escapeXml(model.error) << "</td></tr>\n";
        for (const GalleryLook& look : model.looks) {
            std::ostringstream measures;
            measures.precision(6);
            std::string unwarped, firstCompared;
            for (const GalleryPicture& picture : look.pictures) {
                if (picture.technique == "unwarped") unwarped = picture.file;
                if (compared(picture.technique) && firstCompared.empty()) firstCompared = picture.file;
                if (!picture.measures) continue;
                const auto keys = measureKeys(picture.technique, *picture.measures);
                const auto values = measureValues(*picture.measures);
                for (size_t k = 0; k < keys.size(); ++k)
                    if (std::isfinite(values[k]))  // JSON has no inf or NaN: no value to sort by
                        measures << (measures.tellp() > 0 ? "," : "{") << '"' << keys[k].first << "\":" << values[k];
            }
            if (measures.tellp() > 0) measures << '}';
            html << "<tr data-order=\"" << order++ << "\" data-measures=\"" << escapeXml(measures.str()) << "\"><th>" << name
                 << "</th><td>" << escapeXml(look.title) << "<br><a href=\"" << escapeXml(look.comparePicture)
                 << "\">side by side</a></td>\n<td class=\"compare\"><div class=\"split\" style=\"width:" << page.width
                 << "px;height:" << page.height << "px\"><img class=\"technique\" src=\"" << escapeXml(firstCompared) << "\""
                 << size << " alt=\"\"><img class=\"unwarped\" src=\"" << escapeXml(unwarped) << "\"" << size
                 << " alt=\"\"></div><input type=\"range\" min=\"0\" max=\"100\" step=\"any\" value=\"50\" style=\"width:"
                 << page.width << "px\" aria-label=\"split\"><div class=\"split-ends\" style=\"width:" << page.width
                 << "px\"><span>&#9664; unwarped</span><select aria-label=\"technique\">";
            for (const GalleryPicture& picture : look.pictures)
                if (compared(picture.technique))
                    html << "<option data-src=\"" << escapeXml(picture.file) << "\">" << escapeXml(picture.technique)
                         << "</option>";
            html << "</select><span>&#9654;</span></div></td>\n";
            for (const GalleryPicture& picture : look.pictures) {
                const std::string file = escapeXml(picture.file);
                html << "<td><a href=\"" << file << "\"><img class=\"thumbnail\" src=\"" << file << "\"" << thumbnailSize
                     << " alt=\"" << file << "\"></a>";
                if (picture.measures) {
                    html << "<div class=\"measures\">contrast";
                    for (const ContrastComparison& c : picture.measures->contrast)
                        html << " r" << c.radius << " " << times(c.ratio);
                    html << ", luminance " << times(picture.measures->luminanceRatio);
                    if (!picture.strength.empty()) html << ", auto strength " << escapeXml(picture.strength);
                    html << "</div>";
                }
                html << "</td>\n";
            }
            html << "</tr>\n";
        }
    }
    html << "</tbody></table>\n" << kPageScript << "</body></html>\n";
    return html.str();
}

void writeGalleryPage(const std::filesystem::path& file, const GalleryPage& page) {
    writeFileAtomically(file, galleryPageHtml(page));
}

}  // namespace lw::cli
