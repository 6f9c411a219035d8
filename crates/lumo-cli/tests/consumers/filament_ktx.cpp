// Load a KTX 1.1 cube as Filament's IBL samples do (samples/common/IBL.cpp
// of Filament 1.9: image::KtxBundle, image::ktx::createTexture,
// KtxBundle::getSphericalHarmonics, IndirectLight::Builder) on an Engine
// with the no-op backend, and write what Filament made of it for
// crates/lumo-cli/tests/consumer_loaders.rs:
//
//   filament_ktx IBL.ktx SKYBOX.ktx OUTDIR
//
// OUTDIR/filament.json: for each file Filament's texture format,
// pixel data format and type (as Filament names them), the levels, whether
// it is a cube, its side; the nine SH of the IBL file's `sh` key; and
// "indirect_light": true once IndirectLight::Builder accepted the cube and
// the SH. OUTDIR/{ibl,skybox}_L<level>_F<face>.bin: each face's blob as
// Filament uploads it. Exit 1 with a message where Filament refuses.

#include <filament/Engine.h>
#include <filament/IndirectLight.h>
#include <filament/Skybox.h>
#include <filament/Texture.h>
#include <image/KtxBundle.h>
#include <image/KtxUtility.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace filament;

static const char* format_name(Texture::InternalFormat f) {
    switch (f) {
        case Texture::InternalFormat::R11F_G11F_B10F: return "R11F_G11F_B10F";
        case Texture::InternalFormat::RGB16F: return "RGB16F";
        case Texture::InternalFormat::RGBA16F: return "RGBA16F";
        case Texture::InternalFormat::RGB32F: return "RGB32F";
        case Texture::InternalFormat::RGBA32F: return "RGBA32F";
        case Texture::InternalFormat::RGB8: return "RGB8";
        case Texture::InternalFormat::RGBA8: return "RGBA8";
        default: return "other";
    }
}

static const char* type_name(Texture::Type t) {
    switch (t) {
        case Texture::Type::UINT_10F_11F_11F_REV: return "UINT_10F_11F_11F_REV";
        case Texture::Type::HALF: return "HALF";
        case Texture::Type::FLOAT: return "FLOAT";
        case Texture::Type::UBYTE: return "UBYTE";
        default: return "other";
    }
}

static const char* data_format_name(Texture::Format f) {
    switch (f) {
        case Texture::Format::RGB: return "RGB";
        case Texture::Format::RGBA: return "RGBA";
        default: return "other";
    }
}

static std::vector<uint8_t> read_file(const char* path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "%s: cannot open\n", path);
        std::exit(1);
    }
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

// Describe `ktx` as JSON and dump its blobs as OUTDIR/NAME_L<l>_F<f>.bin.
static std::string describe(const image::KtxBundle& ktx, const std::string& outdir, const char* name) {
    const auto& info = ktx.getInfo();
    std::string s = "{\"format\":\"";
    s += format_name(image::ktx::toTextureFormat(info));
    s += "\",\"data_format\":\"";
    s += data_format_name(image::ktx::toPixelDataFormat(info));
    s += "\",\"type\":\"";
    s += type_name(image::ktx::toPixelDataType(info));
    s += "\",\"compressed\":" + std::string(image::ktx::isCompressed(info) ? "true" : "false");
    s += ",\"cubemap\":" + std::string(ktx.isCubemap() ? "true" : "false");
    s += ",\"side\":" + std::to_string(info.pixelWidth);
    s += ",\"levels\":" + std::to_string(ktx.getNumMipLevels()) + "}";
    for (uint32_t level = 0; level < ktx.getNumMipLevels(); ++level) {
        for (uint32_t face = 0; face < 6; ++face) {
            uint8_t* data = nullptr;
            uint32_t size = 0;
            if (!ktx.getBlob({level, 0, face}, &data, &size)) {
                std::fprintf(stderr, "%s: no blob for level %u face %u\n", name, level, face);
                std::exit(1);
            }
            std::string path = outdir + "/" + name + "_L" + std::to_string(level) + "_F" + std::to_string(face) + ".bin";
            std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), size);
        }
    }
    return s;
}

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: filament_ktx IBL.ktx SKYBOX.ktx OUTDIR\n");
        return 2;
    }
    std::vector<uint8_t> ibl_bytes = read_file(argv[1]), sky_bytes = read_file(argv[2]);
    auto* ibl = new image::KtxBundle(ibl_bytes.data(), uint32_t(ibl_bytes.size()));
    auto* sky = new image::KtxBundle(sky_bytes.data(), uint32_t(sky_bytes.size()));
    std::string ibl_json = describe(*ibl, argv[3], "ibl"), sky_json = describe(*sky, argv[3], "skybox");

    math::float3 sh[9];
    if (!ibl->getSphericalHarmonics(sh)) {
        std::fprintf(stderr, "%s: no spherical harmonics (key \"sh\")\n", argv[1]);
        return 1;
    }
    const uint32_t ibl_levels = ibl->getNumMipLevels();
    Engine* engine = Engine::create(Engine::Backend::NOOP);
    if (!engine) {
        std::fprintf(stderr, "no Filament engine (no-op backend)\n");
        return 1;
    }
    // As IBL.cpp: the cube and the SH into an IndirectLight, the skybox
    // cube into a Skybox. createTexture takes ownership of the bundles (and
    // frees them once uploaded: nothing below reads them).
    Texture* reflections = image::ktx::createTexture(engine, ibl, false);
    Texture* skybox_tex = image::ktx::createTexture(engine, sky, false);
    IndirectLight* light = IndirectLight::Builder().reflections(reflections).irradiance(3, sh).build(*engine);
    Skybox* skybox = Skybox::Builder().environment(skybox_tex).build(*engine);
    bool built = light != nullptr && skybox != nullptr && reflections->getLevels() == ibl_levels;

    // Filament logs to stdout itself: the summary goes to a file.
    std::string json = "{\"ibl\":" + ibl_json + ",\"skybox\":" + sky_json + ",\"sh\":[";
    char num[160];
    for (int i = 0; i < 9; ++i) {
        std::snprintf(num, sizeof num, "%s[%.9g,%.9g,%.9g]", i ? "," : "", sh[i].x, sh[i].y, sh[i].z);
        json += num;
    }
    json += std::string("],\"indirect_light\":") + (built ? "true" : "false") + "}\n";
    std::ofstream(std::string(argv[3]) + "/filament.json") << json;

    engine->destroy(light);
    engine->destroy(skybox);
    engine->destroy(reflections);
    engine->destroy(skybox_tex);
    Engine::destroy(&engine);
    return 0;
}
