// tessera render's cameras: --camera, a --views file, --orbit, and the file names of a sequence.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"

namespace tessera::cli {

namespace {

std::string number(double v) { return (std::ostringstream() << v).str(); }

}  // namespace

ViewProblem viewProblem(const ViewSpec& v) {
    if (v.yfovDegrees && !(*v.yfovDegrees > 0 && *v.yfovDegrees < 180))
        return {"yfov", "must be in (0, 180) degrees, not " + number(*v.yfovDegrees)};
    if (v.matrix) {
        const glm::dmat4& m = v.worldFromView;
        if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1)
            return {"matrix", "is not a camera-to-world transform: its last row must be 0 0 0 1"};
        const glm::dvec3 x(m[0]), y(m[1]), z(m[2]);
        if (!(std::abs(glm::determinant(glm::dmat3(m))) > 1e-12 * glm::length(x) * glm::length(y) * glm::length(z)))
            return {"matrix", "has no rotation: its first three columns are zero or parallel"};
        return {};
    }
    const glm::dvec3 view = v.target - v.eye;
    if (!(glm::length(view) > 0)) return {"target", "is the eye: a camera needs a direction to look in"};
    if (!(glm::length(v.up) > 0)) return {"up", "is zero"};
    if (!(glm::length(glm::cross(glm::normalize(view), glm::normalize(v.up))) > 1e-9))
        return {"up", "is parallel to the view direction"};
    return {};
}

Camera viewCamera(const ViewSpec& v, const Camera& defaults) {
    const double yfov = v.yfovDegrees ? *v.yfovDegrees * std::numbers::pi / 180.0 : defaults.yfov;
    if (!v.matrix) return lookAt(v.eye, v.target, v.up, yfov, defaults.znear, defaults.zfar);
    Camera c = defaults;
    c.worldFromView = v.worldFromView;
    c.yfov = yfov;
    return c;
}

std::vector<ViewSpec> loadViews(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot be read");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
        throw InputError(path + ": is not JSON (" + e.what() + ")");
    } catch (const nlohmann::json::out_of_range& e) {  // a number beyond double
        throw InputError(path + ": a number is not finite in double precision (" + e.what() + ")");
    }
    auto fail = [&](const std::string& pointer, const std::string& problem) {
        throw InputError(path + ": " + pointer + ": " + problem);
    };
    if (!doc.is_array()) fail("/", "expected an array of views");
    if (doc.empty()) fail("/", "the array of views is empty");
    std::vector<ViewSpec> views;
    for (size_t i = 0; i < doc.size(); ++i) {
        const std::string at = "/" + std::to_string(i);
        const nlohmann::json& view = doc[i];
        if (!view.is_object()) fail(at, "expected an object {\"eye\", \"target\", \"up\", \"yfov\"} or {\"matrix\", \"yfov\"}");
        // n finite numbers of member `name`.
        auto numbers = [&](const char* name, size_t n) {
            const nlohmann::json& a = view[name];
            const std::string where = at + "/" + name;
            if (!a.is_array() || a.size() != n) fail(where, "expected an array of " + std::to_string(n) + " numbers");
            std::vector<double> values;
            for (size_t k = 0; k < n; ++k) {
                if (!a[k].is_number()) fail(where + "/" + std::to_string(k), "is not a number");
                values.push_back(a[k].get<double>());
                if (!std::isfinite(values.back())) fail(where + "/" + std::to_string(k), "is not finite");
            }
            return values;
        };
        for (const auto& [key, value] : view.items())
            if (key != "eye" && key != "target" && key != "up" && key != "yfov" && key != "matrix")
                fail(at + "/" + key, "is not a member of a view (eye, target, up, yfov, matrix)");
        ViewSpec v;
        v.matrix = view.contains("matrix");
        if (v.matrix) {
            for (const char* other : {"eye", "target", "up"})
                if (view.contains(other)) fail(at + "/" + other, "a view is given by a matrix or by eye and target, not both");
            const std::vector<double> m = numbers("matrix", 16);
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) v.worldFromView[c][r] = m[size_t(c * 4 + r)];
        } else {
            for (const char* needed : {"eye", "target"})
                if (!view.contains(needed)) fail(at, std::string("has no \"") + needed + "\" (nor a \"matrix\")");
            const std::vector<double> eye = numbers("eye", 3), target = numbers("target", 3);
            v.eye = {eye[0], eye[1], eye[2]};
            v.target = {target[0], target[1], target[2]};
            if (view.contains("up")) {
                const std::vector<double> up = numbers("up", 3);
                v.up = {up[0], up[1], up[2]};
            }
        }
        if (view.contains("yfov")) {
            if (!view["yfov"].is_number()) fail(at + "/yfov", "is not a number");
            v.yfovDegrees = view["yfov"].get<double>();
        }
        if (const ViewProblem p = viewProblem(v); !p.problem.empty()) fail(at + "/" + p.member, p.problem);
        views.push_back(v);
    }
    return views;
}

size_t extensionStart(const std::string& path) {
    const size_t slash = path.find_last_of('/'), dot = path.find_last_of('.');
    return dot != std::string::npos && (slash == std::string::npos || dot > slash) ? dot : path.size();
}

std::string sequencePath(const std::string& output, size_t index) {
    const size_t cut = extensionStart(output);
    char digits[24];
    std::snprintf(digits, sizeof digits, "_%04zu", index);
    return output.substr(0, cut) + digits + output.substr(cut);
}

}  // namespace tessera::cli
