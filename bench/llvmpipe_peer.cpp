// Peer benchmark: the same scene through Mesa's llvmpipe (OSMesa) running the contract's equations in
// GLSL as a plain loop over a light array, against Tessera on the same thread count.
// Prints one Markdown row per scene: Tessera ms, llvmpipe ms, their ratio, and the image difference.
//   tessera_llvmpipe_peer [--threads N] [--width W] [--height H] [--frames N] SCENE...
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "median.h"
#include "tessera/gltf.h"
#include "tessera/image.h"
#include "tessera/phong.h"

namespace {

const char* kVertexShader = R"(#version 430 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 worldFromModel;
uniform mat3 normalMatrix;
uniform mat4 clipFromWorld;
out vec3 worldPosition;
out vec3 worldNormal;
void main() {
    vec4 p = worldFromModel * vec4(position, 1.0);
    worldPosition = p.xyz;
    vec3 n = normalMatrix * normal;
    worldNormal = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0);
    gl_Position = clipFromWorld * p;
}
)";

// The contract's "One fragment", as a plain loop over all lights.
const char* kFragmentShader = R"(#version 430 core
struct Light {
    vec4 positionType;   // xyz, type (0 directional, 1 point, 2 spot)
    vec4 direction;      // normalized
    vec4 ambient, diffuse, specular;
    vec4 attenuation;    // c, l, q, range
    vec4 cone;           // cos(outer), 1 / max(0.001, cos(inner) - cos(outer))
};
layout(std430, binding = 0) buffer Lights { Light lights[]; };
uniform int lightCount;
uniform vec3 eye;
uniform vec3 Ma, Md, Ms, emissive;
uniform float shininess;
uniform bool doubleSided;
in vec3 worldPosition;
in vec3 worldNormal;
out vec4 color;
void main() {
    vec3 P = worldPosition;
    vec3 face = normalize(cross(dFdx(P), dFdy(P)));
    vec3 N = worldNormal;
    if (doubleSided && !gl_FrontFacing) N = -N;
    if (dot(N, N) < 1e-12) N = dot(face, eye - P) < 0.0 ? -face : face; else N = normalize(N);
    vec3 V = normalize(eye - P);
    vec3 sum = vec3(0.0);
    for (int i = 0; i < lightCount; ++i) {
        Light light = lights[i];
        vec3 L;
        float att = 1.0;
        float spot = 1.0;
        int type = int(light.positionType.w);
        if (type == 0) {
            L = -light.direction.xyz;
        } else {
            vec3 D = light.positionType.xyz - P;
            float d = length(D);
            L = d == 0.0 ? N : D / d;
            att = 1.0 / max(light.attenuation.x + light.attenuation.y * d + light.attenuation.z * d * d, 1e-30);
            float range = light.attenuation.w;
            if (range > 0.0) {
                float r = d / range;
                float w = clamp(1.0 - r * r * r * r, 0.0, 1.0);
                att *= w * w;
            }
            if (type == 2) {
                float cd = dot(-L, light.direction.xyz);
                float s = clamp((cd - light.cone.x) * light.cone.y, 0.0, 1.0);
                spot = s * s;
            }
        }
        vec3 ambient = Ma * light.ambient.rgb;
        float NdotL = dot(N, L);
        vec3 diffuse = Md * light.diffuse.rgb * max(0.0, NdotL);
        vec3 specular = vec3(0.0);
        if (NdotL > 0.0) {
            vec3 R = reflect(-L, N);
            float x = max(0.0, dot(R, V));
            specular = Ms * light.specular.rgb * (shininess == 0.0 ? 1.0 : pow(x, shininess));
        }
        sum += att * (ambient + spot * (diffuse + specular));
    }
    color = vec4(clamp(emissive + sum, 0.0, 1.0), 1.0);
}
)";

GLuint compile(GLenum kind, const char* source) {
    const GLuint shader = glCreateShader(kind);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        std::fprintf(stderr, "GLSL compile error: %s\n", log);
        std::exit(1);
    }
    return shader;
}

struct GpuGeometry {
    GLuint vao = 0, buffers[3] = {};
    GLsizei count = 0;
    bool indexed = false;
};

}  // namespace

int main(int argc, char** argv) {
    int threads = 2, width = 1920, height = 1080, frames = 5;
    std::vector<std::string> scenes;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> int {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", a.c_str());
                std::exit(2);
            }
            return std::atoi(argv[++i]);
        };
        if (a == "--threads")
            threads = next();
        else if (a == "--width")
            width = next();
        else if (a == "--height")
            height = next();
        else if (a == "--frames")
            frames = next();
        else
            scenes.push_back(a);
    }
    if (scenes.empty()) {
        std::fprintf(stderr,
                     "usage: tessera_llvmpipe_peer [--threads N] [--width W] [--height H] [--frames N] SCENE...\n");
        return 2;
    }
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);  // before the first context
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              4,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              5,
                              0};
    OSMesaContext context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!context) {
        std::fprintf(stderr, "OSMesa: cannot create a GL 4.5 core context\n");
        return 1;
    }
    tessera::Framebuffer gl;
    if (!tessera::resizeFramebuffer(gl, width, height, tessera::ColorFormat::RGBA8)) return 1;
    if (!OSMesaMakeCurrent(context, gl.rgba8.data(), GL_UNSIGNED_BYTE, width, height)) {
        std::fprintf(stderr, "OSMesaMakeCurrent failed\n");
        return 1;
    }
    OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 at the top, as Tessera's framebuffer
    std::fprintf(stderr, "GL: %s, %s, LP_NUM_THREADS=%d\n", glGetString(GL_RENDERER), glGetString(GL_VERSION), threads);

    const GLuint program = glCreateProgram();
    glAttachShader(program, compile(GL_VERTEX_SHADER, kVertexShader));
    glAttachShader(program, compile(GL_FRAGMENT_SHADER, kFragmentShader));
    glLinkProgram(program);
    glUseProgram(program);
    auto uniform = [&](const char* name) { return glGetUniformLocation(program, name); };

    std::printf(
        "| scene | threads | Tessera ms | llvmpipe ms | llvmpipe / Tessera | max diff | RMSE | > 1 unit "
        "|\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
    tessera::Renderer renderer(threads);
    for (const std::string& path : scenes) {
        std::fprintf(stderr, "%s ...\n", path.c_str());
        const tessera::Scene scene = tessera::loadGltf(path);
        const tessera::Camera camera = tessera::sceneCamera(scene, double(width) / height);
        const std::vector<tessera::Draw> draws = tessera::sceneDraws(scene);

        // Geometry and lights to the GL side.
        std::vector<GpuGeometry> gpu(scene.geometries.size());
        for (size_t g = 0; g < scene.geometries.size(); ++g) {
            const tessera::Geometry& geo = scene.geometries[g];
            GpuGeometry& out = gpu[g];
            glGenVertexArrays(1, &out.vao);
            glBindVertexArray(out.vao);
            glGenBuffers(3, out.buffers);
            glBindBuffer(GL_ARRAY_BUFFER, out.buffers[0]);
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(geo.positions.size() * sizeof(glm::vec3)), geo.positions.data(),
                         GL_STATIC_DRAW);
            glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
            glEnableVertexAttribArray(0);
            std::vector<glm::vec3> normals = geo.normals;
            if (normals.empty())
                normals.assign(geo.positions.size(), glm::vec3(0.0f));  // flat: face normal in the shader
            glBindBuffer(GL_ARRAY_BUFFER, out.buffers[1]);
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(normals.size() * sizeof(glm::vec3)), normals.data(),
                         GL_STATIC_DRAW);
            glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
            glEnableVertexAttribArray(1);
            out.indexed = !geo.indices.empty();
            out.count = GLsizei(out.indexed ? geo.indices.size() : geo.positions.size());
            if (out.indexed) {
                glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, out.buffers[2]);
                glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(geo.indices.size() * 4), geo.indices.data(),
                             GL_STATIC_DRAW);
            }
        }
        std::vector<float> lightData;
        for (const tessera::Light& l : scene.lights) {
            const glm::vec3 dir = glm::normalize(l.direction);
            const double cosInner = std::cos(double(l.innerConeAngle)), cosOuter = std::cos(double(l.outerConeAngle));
            const float type = l.type == tessera::LightType::Directional ? 0.f
                               : l.type == tessera::LightType::Point     ? 1.f
                                                                         : 2.f;
            const float values[28] = {l.position.x,
                                      l.position.y,
                                      l.position.z,
                                      type,
                                      dir.x,
                                      dir.y,
                                      dir.z,
                                      0,
                                      l.ambient.x,
                                      l.ambient.y,
                                      l.ambient.z,
                                      0,
                                      l.diffuse.x,
                                      l.diffuse.y,
                                      l.diffuse.z,
                                      0,
                                      l.specular.x,
                                      l.specular.y,
                                      l.specular.z,
                                      0,
                                      l.constant,
                                      l.linear,
                                      l.quadratic,
                                      l.range,
                                      float(cosOuter),
                                      float(1.0 / std::max(0.001, cosInner - cosOuter)),
                                      0,
                                      0};
            lightData.insert(lightData.end(), values, values + 28);
        }
        GLuint ssbo = 0;
        glGenBuffers(1, &ssbo);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, ssbo);
        glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(std::max<size_t>(lightData.size(), 28) * 4), lightData.data(),
                     GL_STATIC_DRAW);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, ssbo);

        const double aspect = double(width) / height;
        const glm::dmat4 projection = std::isinf(camera.zfar)
                                          ? glm::infinitePerspective(camera.yfov, aspect, camera.znear)
                                          : glm::perspective(camera.yfov, aspect, camera.znear, camera.zfar);
        const glm::mat4 clipFromWorld(projection * tessera::viewFromWorld(camera));
        const glm::vec3 eye(tessera::cameraPosition(camera));
        auto drawGl = [&]() {
            glViewport(0, 0, width, height);
            glEnable(GL_DEPTH_TEST);
            glDepthFunc(GL_LESS);
            glClearColor(0, 0, 0, 1);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            glUniformMatrix4fv(uniform("clipFromWorld"), 1, GL_FALSE, glm::value_ptr(clipFromWorld));
            glUniform3fv(uniform("eye"), 1, glm::value_ptr(eye));
            glUniform1i(uniform("lightCount"), GLint(scene.lights.size()));
            for (const tessera::Instance& inst : scene.instances) {
                const tessera::Material& m = scene.materials[inst.material];
                const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(inst.worldFromModel)));
                glUniformMatrix4fv(uniform("worldFromModel"), 1, GL_FALSE, glm::value_ptr(inst.worldFromModel));
                glUniformMatrix3fv(uniform("normalMatrix"), 1, GL_FALSE, glm::value_ptr(normalMatrix));
                glUniform3fv(uniform("Ma"), 1, glm::value_ptr(m.ambient));
                glUniform3fv(uniform("Md"), 1, glm::value_ptr(m.diffuse));
                glUniform3fv(uniform("Ms"), 1, glm::value_ptr(m.specular));
                glUniform3fv(uniform("emissive"), 1, glm::value_ptr(m.emissive));
                glUniform1f(uniform("shininess"), m.shininess);
                glUniform1i(uniform("doubleSided"), m.doubleSided);
                if (m.doubleSided)
                    glDisable(GL_CULL_FACE);
                else
                    glEnable(GL_CULL_FACE);
                glFrontFace(glm::determinant(glm::mat3(inst.worldFromModel)) < 0 ? GL_CW : GL_CCW);
                const GpuGeometry& g = gpu[inst.geometry];
                glBindVertexArray(g.vao);
                if (g.indexed)
                    glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
                else
                    glDrawArrays(GL_TRIANGLES, 0, g.count);
            }
            glFinish();
        };
        tessera::Framebuffer fb;
        if (!tessera::resizeFramebuffer(fb, width, height, tessera::ColorFormat::RGBA8,
                                        tessera::DepthOutput::Discard))  // as the CLI
            return 1;
        auto drawTessera = [&] { tessera::renderPhong(renderer, scene, draws, camera, {}, fb); };
        auto timeMs = [](auto&& fn) {
            const auto start = std::chrono::steady_clock::now();
            fn();
            return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        };
        // The renderers take turns, so that both see the same phases of a shared machine; each turn
        // is an untimed frame (caches and allocations back to the renderer's steady state, as in an
        // application's frame loop) and a timed one. The ratio is of the two medians.
        std::vector<double> glFrames, tesseraFrames;
        for (int f = 0; f < frames; ++f) {
            drawGl();
            glFrames.push_back(timeMs(drawGl));
            drawTessera();
            tesseraFrames.push_back(timeMs(drawTessera));
        }
        const double glMs = tessera::median(glFrames), tesseraMs = tessera::median(tesseraFrames);
        const tessera::ImageDifference d = tessera::compareImages(fb, gl);
        std::printf("| %s | %d | %.2f | %.2f | %.1fx | %.0f | %.3f | %.3f%% |\n",
                    std::filesystem::path(path).stem().c_str(), threads, tesseraMs, glMs, glMs / tesseraMs, d.maxAbs,
                    d.rmse, 100 * d.fractionAbove1);
        std::fflush(stdout);
        for (GpuGeometry& g : gpu) {
            glDeleteBuffers(3, g.buffers);
            glDeleteVertexArrays(1, &g.vao);
        }
        glDeleteBuffers(1, &ssbo);
    }
    OSMesaDestroyContext(context);
    return 0;
}
