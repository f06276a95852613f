// The `lightwarp` Python module (docs/python.md): keyword arguments become the options of
// `lightwarp render`, numpy arrays become meshes and environment maps, and results come back
// as arrays Python owns. The GPU work runs without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "lightwarp/error.hpp"
#include "lightwarp/node.hpp"
#include "options.hpp"
#include "session.hpp"
#include "validation_gate.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace lw::python {
namespace {

// Where an installed module finds the nodes' GLSL: the prefix's share/lightwarp/shaders,
// LIGHTWARP_PYTHON_SHADERS_FROM_MODULE from the module's folder. A module in the build tree
// has none there and uses the source tree's (packageShaderPaths()).
std::vector<fs::path> shaderSearchPaths() {
    // The module's file, before Python has set its __file__.
    Dl_info self{};
    if (dladdr(reinterpret_cast<void*>(&shaderSearchPaths), &self) == 0 || !self.dli_fname) return packageShaderPaths();
    std::error_code error;
    const fs::path installed = fs::path(self.dli_fname).parent_path() / LIGHTWARP_PYTHON_SHADERS_FROM_MODULE;
    if (fs::is_regular_file(installed / "lighting.comp", error)) return {fs::weakly_canonical(installed)};
    return packageShaderPaths();
}
std::vector<fs::path> moduleShaderPaths;

std::string text(const py::handle& value) { return py::str(value).cast<std::string>(); }

// A path argument: str or os.PathLike.
std::string pathText(const py::handle& value, const char* argument) {
    if (py::isinstance<py::str>(value)) return value.cast<std::string>();
    if (py::hasattr(value, "__fspath__")) return text(value.attr("__fspath__")());
    throw Error(std::string(argument) + ": a path (str or os.PathLike), got " + text(py::type::of(value).attr("__name__")));
}

nlohmann::json toJson(const py::handle& value) {
    return nlohmann::json::parse(py::module_::import("json").attr("dumps")(value).cast<std::string>());
}

py::object fromJson(const std::string& json) { return py::module_::import("json").attr("loads")(json); }

// A float64 copy of a numeric array, or an Error naming the argument.
py::array_t<double> floatArray(const py::handle& value, const std::string& argument) {
    py::array array = py::array::ensure(value);
    if (!array || (array.dtype().kind() != 'f' && array.dtype().kind() != 'i' && array.dtype().kind() != 'u'))
        throw Error(argument + ": a numeric array, got " + text(py::type::of(value).attr("__name__")));
    return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
}

std::string shapeText(const py::array& array) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < array.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(array.shape(d));
    return shape + (array.ndim() == 1 ? ",)" : ")");
}

void requireShape(const py::array& array, const std::string& argument, py::ssize_t rows,
                  std::initializer_list<py::ssize_t> columns, const char* expected) {
    bool ok = array.ndim() == 2 && (rows < 0 || array.shape(0) == rows);
    if (ok) {
        ok = false;
        for (py::ssize_t c : columns) ok = ok || array.shape(1) == c;
    }
    if (!ok) throw Error(argument + ": shape " + expected + ", got " + shapeText(array));
}

// Rows of 3 finite floats.
std::vector<glm::vec3> vec3Rows(const py::handle& value, const std::string& argument, py::ssize_t rows) {
    const py::array_t<double> array = floatArray(value, argument);
    requireShape(array, argument, rows, {3}, rows < 0 ? "(N, 3)" : "(N, 3) with N the number of positions");
    std::vector<glm::vec3> out(size_t(array.shape(0)));
    const double* data = array.data();
    for (size_t i = 0; i < out.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double x = data[3 * i + c];
            if (!std::isfinite(x) || std::abs(x) > 3.4e38)
                throw Error(argument + ": row " + std::to_string(i) + " is not finite in float32");
            out[i][c] = float(x);
        }
    }
    return out;
}

// A triangle mesh from numpy arrays, checked when made (docs/python.md).
struct PyMesh {
    MeshArrays arrays;

    PyMesh(const py::handle& positions, const py::handle& indices, const py::handle& normals, const py::handle& colors) {
        arrays.positions = vec3Rows(positions, "Mesh positions", -1);
        const py::ssize_t count = py::ssize_t(arrays.positions.size());
        if (count == 0) throw Error("Mesh positions: no vertices");
        py::array index = py::array::ensure(indices);
        if (!index || (index.dtype().kind() != 'i' && index.dtype().kind() != 'u'))
            throw Error("Mesh indices: an integer array, got " +
                        (index ? "dtype " + text(index.dtype()) : text(py::type::of(indices).attr("__name__"))));
        if (!((index.ndim() == 2 && index.shape(1) == 3) || (index.ndim() == 1 && index.shape(0) % 3 == 0)))
            throw Error("Mesh indices: shape (M, 3) or (3M,), got " + shapeText(index));
        if (index.size() == 0) throw Error("Mesh indices: no triangles");
        const auto wide = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(index);
        arrays.indices.resize(size_t(wide.size()));
        for (size_t i = 0; i < arrays.indices.size(); ++i) {
            const int64_t v = wide.data()[i];
            if (v < 0 || v >= count)
                throw Error("Mesh indices: entry " + std::to_string(i) + " is " + std::to_string(v) + ", not in [0, " +
                            std::to_string(count) + ")");
            arrays.indices[i] = uint32_t(v);
        }
        if (!normals.is_none()) arrays.normals = vec3Rows(normals, "Mesh normals", count);
        if (!colors.is_none()) {
            const py::array raw = py::array::ensure(colors);
            const bool bytes = raw && raw.dtype().kind() == 'u' && raw.dtype().itemsize() == 1;
            const py::array_t<double> color = floatArray(colors, "Mesh colors");
            requireShape(color, "Mesh colors", count, {3, 4}, "(N, 3) or (N, 4) with N the number of positions");
            const py::ssize_t channels = color.shape(1);
            arrays.colors.resize(size_t(count));
            for (py::ssize_t i = 0; i < count; ++i)
                for (int c = 0; c < 3; ++c) {
                    const double x = color.data()[i * channels + c] / (bytes ? 255.0 : 1.0);
                    if (!(x >= 0.0 && x <= 1.0))
                        throw Error("Mesh colors: row " + std::to_string(i) + " is not in [0, 1] (uint8: [0, 255])");
                    arrays.colors[size_t(i)][c] = float(x);
                }
        }
    }
};

// An (H, W, 3 or 4) lat-long map: alpha 1 when absent.
ImageRGBA32F environmentImage(const py::handle& value) {
    const py::array_t<double> array = floatArray(value, "env");
    if (array.ndim() != 3 || (array.shape(2) != 3 && array.shape(2) != 4))
        throw Error("env: shape (H, W, 3) or (H, W, 4), got " + shapeText(array));
    ImageRGBA32F image;
    image.height = uint32_t(array.shape(0));
    image.width = uint32_t(array.shape(1));
    const py::ssize_t channels = array.shape(2);
    image.texels.resize(size_t(image.width) * image.height * 4, 1.0f);
    for (size_t p = 0; p < size_t(image.width) * image.height; ++p)
        for (py::ssize_t c = 0; c < channels; ++c) {
            const double x = array.data()[p * size_t(channels) + size_t(c)];
            if (!std::isfinite(x)) throw Error("env: texel " + std::to_string(p) + " is not finite");
            image.texels[p * 4 + size_t(c)] = float(x);
        }
    return image;
}

// An image as a float32 (H, W, 4) array that owns its texels.
py::array_t<float> toArray(ImageRGBA32F image) {
    auto* texels = new std::vector<float>(std::move(image.texels));
    py::capsule owner(texels, [](void* p) { delete static_cast<std::vector<float>*>(p); });
    return py::array_t<float>({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(4)}, texels->data(), owner);
}

std::string number(double value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    return buffer;
}

std::string vec3Text(const py::handle& value, const char* argument) {
    const std::vector<double> v = value.cast<std::vector<double>>();
    if (v.size() != 3) throw Error(std::string(argument) + ": three numbers x, y, z");
    return number(v[0]) + "," + number(v[1]) + "," + number(v[2]);
}

// eye, target, fov and ortho_height as the --eye, --target, --fov and --ortho-height options.
void addCameraArguments(std::vector<std::string>& args, const py::object& eye, const py::object& target, const py::object& fov,
                        const py::object& orthoHeight) {
    const auto add = [&](const char* option, const std::string& value) {
        args.push_back(option);
        args.push_back(value);
    };
    if (!eye.is_none()) add("--eye", vec3Text(eye, "eye"));
    if (!target.is_none()) add("--target", vec3Text(target, "target"));
    if (!fov.is_none()) add("--fov", number(fov.cast<double>()));
    if (!orthoHeight.is_none()) add("--ortho-height", number(orthoHeight.cast<double>()));
}

// What the Python arguments of render() and Session() say, as `lightwarp render` options.
SessionOptions sessionOptions(const py::object& model, const py::object& env, uint32_t width, uint32_t height,
                              const py::object& camera, const py::object& eye, const py::object& target, const py::object& fov,
                              const py::object& orthoHeight, const py::object& up, const py::object& params,
                              const py::object& graph, bool vertexColors, const py::object& compare, bool matched,
                              bool compensateLuminance, const py::object& targetContrast, bool validation,
                              const py::object& device) {
    SessionOptions options;
    options.validation = validation;
    options.host.shaderPaths = moduleShaderPaths;
    std::vector<std::string>& args = options.arguments;
    const auto add = [&](const char* option, const std::string& value) {
        args.push_back(option);
        args.push_back(value);
    };
    if (py::isinstance<PyMesh>(model)) {
        options.host.model = sceneFromMeshArrays(model.cast<const PyMesh&>().arrays, "Mesh", SceneLimits{}, cli::printDiagnostic,
                                                 ModelOptions{vertexColors});
    } else {
        add("--model", pathText(model, "model"));
    }
    if (!env.is_none()) {
        if (py::isinstance<py::str>(env) || py::hasattr(env, "__fspath__"))
            add("--env", pathText(env, "env"));
        else
            options.host.environment = environmentImage(env);
    }
    add("--width", std::to_string(width));
    add("--height", std::to_string(height));
    if (!camera.is_none()) add("--camera", text(camera));
    addCameraArguments(args, eye, target, fov, orthoHeight);
    if (!up.is_none()) add("--up", text(up));
    if (!device.is_none()) add("--device", text(device));
    if (!vertexColors) args.push_back("--no-vertex-colors");
    if (!graph.is_none()) {
        if (py::isinstance<py::dict>(graph))
            options.host.graph = NodeGraph::fromJson(toJson(graph), "graph");
        else
            add("--graph", pathText(graph, "graph"));
    }
    // compare: True for --compare's default panels, or the technique names as --techniques.
    if (py::isinstance<py::bool_>(compare)) {
        if (compare.cast<bool>()) args.push_back("--compare");
    } else {
        std::string list;
        for (const py::handle name : compare) list += (list.empty() ? "" : ",") + text(name);
        add("--techniques", list);
    }
    if (matched) args.push_back("--matched");
    if (compensateLuminance) args.push_back("--compensate-luminance");
    if (!targetContrast.is_none()) add("--target-contrast", number(targetContrast.cast<double>()));
    if (!params.is_none())
        for (const auto& [name, value] : params.cast<py::dict>())
            options.host.params.emplace_back(text(name),
                                             py::isinstance<py::str>(value) ? nlohmann::json(text(value)) : toJson(value));
    return options;
}

struct PyResult {
    py::array_t<float> image;
    py::dict aovs;
    py::object report, compare;
};

// Session's render without the GIL; a KeyboardInterrupt (or any exception a signal handler
// raises) stops it at the next frame and is raised here.
PyResult renderSession(Session& session, uint32_t frames, const std::vector<std::string>& aovs, bool accumulate) {
    std::optional<py::error_already_set> raised;
    std::optional<RenderOutput> output;
    {
        std::unique_lock lock(session.busy(), std::try_to_lock);
        if (!lock) throw Error("the session is in use by another thread");
        py::gil_scoped_release released;
        output = session.render(frames, aovs, accumulate, [&] {
            py::gil_scoped_acquire held;
            if (PyErr_CheckSignals() == 0) return false;
            raised.emplace();
            return true;
        });
    }
    if (raised) throw std::move(*raised);
    if (!output) throw Error("render stopped");  // nothing else stops it
    PyResult result;
    result.image = toArray(std::move(output->image));
    for (auto& [name, image] : output->aovs) result.aovs[py::str(name)] = toArray(std::move(image));
    result.report = fromJson(output->reportJson);
    result.compare = output->compareJson ? fromJson(*output->compareJson) : py::none();
    return result;
}

std::unique_ptr<Session> openSession(SessionOptions options) {
    py::gil_scoped_release released;
    return std::make_unique<Session>(std::move(options));
}

py::list nodeTypes() {
    py::list types;
    for (const NodeTypeInfo* info : NodeRegistry::instance().types()) {
        const auto slots = [](const std::vector<SlotInfo>& list) {
            py::list out;
            for (const SlotInfo& slot : list)
                out.append(py::dict(py::arg("name") = slot.name,
                                    py::arg("kind") = slot.kind == SlotKind::Image ? "image" : "buffer",
                                    py::arg("description") = slot.description, py::arg("optional") = slot.optional));
            return out;
        };
        py::list params;
        for (const ParamInfo& param : info->params) {
            py::dict entry(py::arg("name") = param.name, py::arg("type") = paramTypeName(param.type),
                           py::arg("default") = fromJson(param.defaultValue.dump()), py::arg("description") = param.description,
                           py::arg("changes_graph") = param.changesGraph);
            entry["min"] = param.min ? py::cast(*param.min) : py::none();
            entry["max"] = param.max ? py::cast(*param.max) : py::none();
            entry["choices"] = param.choices;
            params.append(entry);
        }
        types.append(py::dict(py::arg("type") = info->type, py::arg("description") = info->description,
                              py::arg("inputs") = slots(info->inputs), py::arg("outputs") = slots(info->outputs),
                              py::arg("params") = params));
    }
    return types;
}

py::dict cameraDict(const Camera& camera) {
    const auto vec = [](const glm::vec3& v) { return py::make_tuple(v.x, v.y, v.z); };
    return py::dict(py::arg("camera") = camera.projection == Camera::Projection::Orthographic ? "ortho" : "perspective",
                    py::arg("eye") = vec(camera.eye), py::arg("target") = vec(camera.target), py::arg("fov") = camera.fovYDegrees,
                    py::arg("ortho_height") = camera.orthoHeight);
}

constexpr const char* kRenderDoc =
    R"(render(model="default", env=None, width=800, height=600, frames=1, *, camera=None, eye=None, target=None, fov=None, ortho_height=None, up=None, params=None, graph=None, aovs=(), compare=False, matched=False, compensate_luminance=False, target_contrast=None, vertex_colors=True, validation=False, device=None) -> Result

Render a model headless, as `lightwarp render` does with the same options, and return
the images as numpy arrays.

model   a .gltf/.glb/.ply/.obj/.stl path, a built-in name (default, sphere, cylinder,
        torus, bumpy) or a lightwarp.Mesh
env     a lat-long map path (.hdr, .exr, .png...) or a float (H, W, 3|4) array (2:1);
        None: the procedural sky
frames  frames to render; progressive accumulation averages them
camera  "perspective" or "ortho"; eye, target: (x, y, z); fov: degrees;
        ortho_height: world height; up: "y" or "z" (the model's up axis)
params  {"node.param": value} as --set: a str as its text, anything else as JSON
graph   a graph file path or a dict in the graph-file format
aovs    names as --aov takes them: normal, depth, albedo, color, curvature or node.slot
compare True: unwarped | warped | curvature side by side in Result.image, each
        measured against unwarped in Result.compare; or a list of technique names
        (--techniques: unwarped, warped, radiance_scaling, radiance_scaling_per_light,
        cavity, lit_sphere, curvature)
matched every compared technique's strength auto (--matched); a strength set to
        "auto" in params is chosen too, to reach target_contrast (--target-contrast,
        default 1.2), reported in Result.report["matched"]
compensate_luminance  with auto strengths: the gain alone is sought and each panel is
        shown at the unwarped image's mean luminance (--compensate-luminance)
validation  run under the Khronos validation layer; any message raises lightwarp.Error

Raises lightwarp.Error with the line the CLI prints; KeyboardInterrupt stops at the next frame.)";

}  // namespace
}  // namespace lw::python

PYBIND11_MODULE(lightwarp, m) {
    using namespace lw::python;
    m.doc() =
        "lightwarp: light warping (Vergne et al. 2009) and its render graph, headless, from Python.\n"
        "See docs/python.md. render() for one image, Session for many, nodes() for what a graph can hold.";
    moduleShaderPaths = shaderSearchPaths();

    static py::exception<lw::Error> error(m, "Error", PyExc_RuntimeError);
    error.doc() = "Bad input or a failed render: the one-line message `lightwarp render` prints.";
    py::register_exception_translator([](std::exception_ptr thrown) {
        try {
            if (thrown) std::rethrow_exception(thrown);
        } catch (const lw::Error& e) {
            error(e.what());
        } catch (const py::cast_error& e) {
            error(e.what());
        }
    });

    py::class_<PyMesh>(m, "Mesh",
                       "A triangle mesh from numpy arrays, checked when made.\n\n"
                       "positions (N, 3) float; indices (M, 3) or (3M,) integers below N, counter-clockwise;\n"
                       "normals (N, 3) float or None (computed, split at 60-degree creases);\n"
                       "colors (N, 3|4) uint8 [0, 255] or float [0, 1], sRGB, the albedo (alpha unused) or None.\n"
                       "Bad arrays raise lightwarp.Error naming the argument.")
        .def(py::init<const py::handle&, const py::handle&, const py::handle&, const py::handle&>(), py::arg("positions"),
             py::arg("indices"), py::arg("normals") = py::none(), py::arg("colors") = py::none())
        .def_property_readonly("vertex_count", [](const PyMesh& mesh) { return mesh.arrays.positions.size(); })
        .def_property_readonly("triangle_count", [](const PyMesh& mesh) { return mesh.arrays.indices.size() / 3; })
        .def("__repr__", [](const PyMesh& mesh) {
            return "lightwarp.Mesh(" + std::to_string(mesh.arrays.positions.size()) + " vertices, " +
                   std::to_string(mesh.arrays.indices.size() / 3) + " triangles)";
        });

    py::class_<PyResult>(m, "Result", "What a render returns; every array is float32 and owned by Python.")
        .def_readonly("image", &PyResult::image,
                      "(H, W, 4) in [0, 1]: the tone-mapped image a PNG of `render --out` holds, before 8-bit rounding")
        .def_readonly("aovs", &PyResult::aovs, "{name: (H, W, 4) linear float32} for each name asked for")
        .def_readonly("report", &PyResult::report, "the `render --report` JSON as a dict (docs/reports.md)")
        .def_readonly("compare", &PyResult::compare, "the report's compare section (compare=True), else None");

    py::class_<Session>(m, "Session",
                        "A device, a scene and a graph kept between renders: a render after set() or camera()\n"
                        "re-runs only the passes whose inputs changed. Use as a context manager or close() it.\n"
                        "One thread at a time (a concurrent call raises lightwarp.Error).")
        .def(py::init([](const py::object& model, const py::object& env, uint32_t width, uint32_t height,
                         const py::object& camera, const py::object& eye, const py::object& target, const py::object& fov,
                         const py::object& orthoHeight, const py::object& up, const py::object& params, const py::object& graph,
                         bool vertexColors, const py::object& compare, bool matched, bool compensateLuminance,
                         const py::object& targetContrast, bool validation, const py::object& device) {
                 return openSession(sessionOptions(model, env, width, height, camera, eye, target, fov, orthoHeight, up, params,
                                                   graph, vertexColors, compare, matched, compensateLuminance, targetContrast,
                                                   validation, device));
             }),
             py::arg("model") = "default", py::arg("env") = py::none(), py::arg("width") = 800, py::arg("height") = 600,
             py::kw_only(), py::arg("camera") = py::none(), py::arg("eye") = py::none(), py::arg("target") = py::none(),
             py::arg("fov") = py::none(), py::arg("ortho_height") = py::none(), py::arg("up") = py::none(),
             py::arg("params") = py::none(), py::arg("graph") = py::none(), py::arg("vertex_colors") = true,
             py::arg("compare") = false, py::arg("matched") = false, py::arg("compensate_luminance") = false,
             py::arg("target_contrast") = py::none(), py::arg("validation") = false, py::arg("device") = py::none(),
             "Session(model=\"default\", env=None, width=800, height=600, *, the options of render() but frames and aovs)")
        .def(
            "render",
            [](Session& session, uint32_t frames, const std::vector<std::string>& aovs, bool accumulate) {
                return renderSession(session, frames, aovs, accumulate);
            },
            py::arg("frames") = 1, py::arg("aovs") = std::vector<std::string>{}, py::arg("accumulate") = false,
            "render(frames=1, aovs=(), accumulate=False) -> Result\n\n"
            "Accumulation starts afresh (the image equals lightwarp.render with the same settings)\n"
            "unless accumulate=True continues the last render's frames.")
        .def(
            "set",
            [](Session& session, const std::string& name, const py::object& value) {
                session.set(name, py::isinstance<py::str>(value) ? nlohmann::json(text(value)) : toJson(value));
            },
            py::arg("name"), py::arg("value"), "set(\"node.param\", value): as render()'s params; applies on the next render")
        .def(
            "get", [](const Session& session, const std::string& name) { return fromJson(session.get(name).dump()); },
            py::arg("name"), "get(\"node.param\") -> the parameter's value")
        .def(
            "camera",
            [](Session& session, const py::object& eye, const py::object& target, const py::object& fov,
               const py::object& orthoHeight) {
                // The checks and messages of render()'s camera options.
                std::vector<std::string> args;
                addCameraArguments(args, eye, target, fov, orthoHeight);
                const lw::CameraOverrides overrides = lw::cli::parseCameraOverrides(
                    lw::cli::OptionReader("camera", args, lw::cli::sceneValueOptions(), lw::cli::sceneFlags()));
                lw::applyOverrides(session.camera(), overrides);
                return cameraDict(session.camera());
            },
            py::kw_only(), py::arg("eye") = py::none(), py::arg("target") = py::none(), py::arg("fov") = py::none(),
            py::arg("ortho_height") = py::none(),
            "camera(*, eye=None, target=None, fov=None, ortho_height=None) -> dict\n\n"
            "Moves the camera (what is given) and returns it; the next render re-runs every pass.")
        .def_property_readonly(
            "stats",
            [](const Session& session) {
                return py::dict(py::arg("renders") = session.renders(), py::arg("graph_builds") = session.graphBuilds(),
                                py::arg("scene_id") = session.sceneId());
            },
            "{renders, graph_builds, scene_id}: what the session did; scene_id names the GPU scene, never reloaded")
        .def("close", &Session::close, "Releases the device; raises lightwarp.Error if validation reported anything")
        .def_property_readonly("closed", &Session::closed)
        .def("__enter__", [](Session& session) -> Session& { return session; })
        .def("__exit__", [](Session& session, const py::object&, const py::object&, const py::object&) { session.close(); });

    m.def(
        "render",
        [](const py::object& model, const py::object& env, uint32_t width, uint32_t height, uint32_t frames,
           const py::object& camera, const py::object& eye, const py::object& target, const py::object& fov,
           const py::object& orthoHeight, const py::object& up, const py::object& params, const py::object& graph,
           const std::vector<std::string>& aovs, const py::object& compare, bool matched, bool compensateLuminance,
           const py::object& targetContrast, bool vertexColors, bool validation, const py::object& device) {
            std::unique_ptr<Session> session = openSession(
                sessionOptions(model, env, width, height, camera, eye, target, fov, orthoHeight, up, params, graph, vertexColors,
                               compare, matched, compensateLuminance, targetContrast, validation, device));
            PyResult result = renderSession(*session, frames, aovs, false);
            session->close();
            return result;
        },
        py::arg("model") = "default", py::arg("env") = py::none(), py::arg("width") = 800, py::arg("height") = 600,
        py::arg("frames") = 1, py::kw_only(), py::arg("camera") = py::none(), py::arg("eye") = py::none(),
        py::arg("target") = py::none(), py::arg("fov") = py::none(), py::arg("ortho_height") = py::none(),
        py::arg("up") = py::none(), py::arg("params") = py::none(), py::arg("graph") = py::none(),
        py::arg("aovs") = std::vector<std::string>{}, py::arg("compare") = false, py::arg("matched") = false,
        py::arg("compensate_luminance") = false, py::arg("target_contrast") = py::none(), py::arg("vertex_colors") = true,
        py::arg("validation") = false, py::arg("device") = py::none(), kRenderDoc);

    m.def("nodes", &nodeTypes, "nodes() -> list of dicts: every node type with its slots and parameters (`graph --nodes`)");
    m.def("_validation_messages", &lw::cli::validationMessagesSeen, "validation messages seen by this process (tests)");
    m.def(
        "_shader_paths",
        [] {
            std::vector<std::string> paths;
            for (const fs::path& path : moduleShaderPaths) paths.push_back(path.string());
            return paths;
        },
        "where the module looks for the nodes' GLSL (tests)");
}
