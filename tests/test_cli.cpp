// `kiln` as a user runs it: bad input gives `kiln: error: FILE:LINE: ...`, a
// non-zero exit and no output file; good input writes the EXR (and PNG, deep
// samples); an interrupted render keeps what it has.
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "reconstruct/filters/filter.h"
#include "render/film/film.h"
#include "render/io/image_io.h"
#include "render/samplers/sampler.h"
#include "tests/cli_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

const char* kSensor = R"(<sensor type="perspective"><film type="hdrfilm">
<integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
)";

TEST_F(Cli, BadInputIsAClearError) {
  expectFailure("render " + out("missing.xml"), {"missing.xml", "not found"});
  const std::string bad =
      write("bad.xml", "<scene version=\"3.0.0\">\n<shape type=\"cube\">\n</scene>\n");
  expectFailure("render " + bad, {"bad.xml:3:", "malformed XML"});
  const std::string unk =
      write("unknown.xml", std::string("<scene version=\"3.0.0\">\n") + kSensor +
                               "<shape type=\"teapot\"/>\n</scene>\n");
  expectFailure("render " + unk, {"unknown.xml:4:", "teapot"});
  const std::string nanm = write(
      "nan.xml",
      std::string("<scene version=\"3.0.0\">\n") + kSensor +
          "<shape type=\"cube\"><transform name=\"to_world\">\n"
          "<matrix value=\"1 0 0 0 0 nan 0 0 0 0 1 0 0 0 0 1\"/></transform></shape>\n</scene>\n");
  expectFailure("render " + nanm, {"nan.xml:5:", "not a finite number"});
  const std::string sing =
      write("singular.xml", std::string("<scene version=\"3.0.0\">\n") + kSensor +
                                "<shape type=\"cube\"><transform name=\"to_world\">\n"
                                "<scale value=\"1 0 1\"/></transform></shape>\n</scene>\n");
  expectFailure("render " + sing, {"singular.xml:5:", "singular"});
  const std::string mesh = write("mesh.xml", std::string("<scene version=\"3.0.0\">\n") + kSensor +
                                                 "<shape type=\"obj\">\n<string name=\"filename\" "
                                                 "value=\"nowhere.obj\"/></shape>\n</scene>\n");
  expectFailure("render " + mesh, {"mesh.xml:5:", "nowhere.obj", "not found"});
  expectFailure("render " + cornell + " -D resx=0", {"cornell-box.xml", "resolution 0x256"});
  expectFailure("render " + cornell + " -D resx=100000", {"out of range"});
  expectFailure("render " + cornell + " --spp 0", {"--spp"});
  expectFailure("render " + cornell + " -D resx=16384 -D resy=16384", {"the film needs", "GiB"});
  expectFailure("render " + cornell + " -D nosuch=1", {"nosuch", "not used"});
  expectFailure("render " + cornell + " --integrator photon", {"unknown integrator \"photon\""});
  expectFailure("render " + cornell + " --rfilter lanczos", {"lanczos"});
  const CliResult r =
      kiln("render " + cornell + " -D resx=8 -D resy=8 --spp 1 -o /nonexistent-dir/x.exr");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("kiln: error: /nonexistent-dir/x.exr: the folder"), std::string::npos)
      << r.output;
}

// A repeatable option takes one value per occurrence, so options may come
// before the positionals; `--sampler best` names the sampler docs/speed.md
// measures best.
TEST_F(Cli, OptionsMayPrecedeThePositionalsAndBestNamesASampler) {
  const std::string exr = out("d.exr");
  const CliResult r =
      kiln("render --sampler best -D resx=8 -D resy=6 " + cornell + " --spp 2 -o " + exr);
  ASSERT_EQ(r.code, 0) << r.output;
  const Image img = readImage(exr);
  EXPECT_EQ(img.width, 8);
  EXPECT_EQ(img.height, 6);
  EXPECT_EQ(img.metadata.at("kiln:sampler"), kBestSampler);
  const CliResult c = kiln("compare --metric relmse,psnr " + exr + " --ref " + exr);
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_NE(c.output.find("psnr"), std::string::npos) << c.output;
}

TEST_F(Cli, RendersExrPngAndDeepSamples) {
  const std::string exr = out("c.exr"), png = out("c.png"), deep = out("s.exr");
  const CliResult r = kiln("render " + cornell + " -D resx=16 -D resy=12 --spp 4 --seed 2 -o " +
                           exr + " --png " + png + " --samples " + deep);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("4 spp"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rays/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 NaN/Inf"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\r"), std::string::npos) << "progress bar drawn into a pipe";
  const Image img = readImage(exr);
  EXPECT_EQ(img.width, 16);
  EXPECT_EQ(img.height, 12);
  EXPECT_EQ(img.metadata.at("kiln:seed"), "2");
  EXPECT_TRUE(fs::exists(png));

  auto in = OIIO::ImageInput::open(deep);
  ASSERT_TRUE(in);
  ASSERT_TRUE(in->spec().deep);
  OIIO::DeepData dd;
  ASSERT_TRUE(in->read_native_deep_image(0, 0, dd));
  ASSERT_EQ(dd.pixels(), 16 * 12);
  const int rc = in->spec().channelindex("R"), ic = in->spec().channelindex("sampleIndex");
  ASSERT_GE(rc, 0);
  ASSERT_GE(ic, 0);
  const int p = 5 * 16 + 7;
  ASSERT_EQ(dd.samples(p), 4);
  double sum = 0;
  for (int s = 0; s < 4; ++s) {
    sum += dd.deep_value(p, rc, s);
    EXPECT_EQ(dd.deep_value_uint(p, ic, s), uint32_t(s));
  }
  EXPECT_NEAR(sum / 4, img.at(7, 5, img.channel("R")), 1e-5);
}

TEST_F(Cli, DegenerateTrianglesAreSkippedAndReported) {
  std::ofstream(dir / "tri.obj")
      << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 2 2\nf 1 2 3\nf 1 1 4\nf 4 4 4\n";
  const std::string scene =
      write("tri.xml",
            std::string("<scene version=\"3.0.0\">\n") + kSensor +
                "<shape type=\"obj\"><string name=\"filename\" value=\"tri.obj\"/>\n"
                "<emitter type=\"area\"><rgb name=\"radiance\" value=\"1\"/></emitter></shape>\n"
                "</scene>\n");
  const CliResult r = kiln("render " + scene + " --spp 1 -o " + out("t.exr"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped 2 degenerate triangles"), std::string::npos) << r.output;
}

TEST_F(Cli, InterruptedRenderKeepsWhatItHas) {
  const std::string exr = out("i.exr");
  const pid_t pid = spawnKiln(
      {"render", cornell, "-D", "resx=64", "-D", "resy=64", "--spp", "1000000", "-o", exr, "-q"});
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  kill(pid, SIGINT);
  EXPECT_EQ(waitKiln(pid), 130);  // interrupted, not a crash: it exits by itself
  const Image img = readImage(exr);
  const int spp = std::stoi(img.metadata.at("kiln:spp"));
  EXPECT_GE(spp, 1);
  EXPECT_LT(spp, 1000000);
  EXPECT_GE(img.at(10, 10, img.channel("spp")), float(spp));
  EXPECT_TRUE(fs::exists(exr + ".ckpt"));
}

TEST_F(Cli, TimeLimitStopsTheRender) {
  const std::string exr = out("t.exr");
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r =
      kiln("render " + cornell + " -D resx=32 -D resy=32 --spp 1000000 --time-limit 1 -o " + exr);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(secs, 10);  // generous: process start and scene build on a loaded machine
  EXPECT_NE(r.output.find("stopped early"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(exr));
}

TEST_F(Cli, ReconstructFiltersAnExrAndRejectsBadInput) {
  const std::string in = out("in.exr"), o = out("f.exr");
  ASSERT_EQ(kiln("render " + cornell + " -D resx=24 -D resy=16 --spp 8 -o " + in).code, 0);
  const CliResult r = kiln("reconstruct " + in + " --filter atrous --param levels=3 -o " + o);
  ASSERT_EQ(r.code, 0) << r.output;
  const Image img = readImage(o);
  EXPECT_EQ(img.metadata.at("kiln:filter"), "atrous");
  EXPECT_GE(img.channel("error.R"), 0);
  EXPECT_GE(img.channel("albedo.G"), 0);  // the input's AOVs are kept
  EXPECT_GE(img.channel("halfA.R"), 0);
  const auto expect = [&](const std::string& args, const std::string& part) {
    const std::string bad = out("bad.exr");
    const CliResult b = kiln(args + " -o " + bad);
    EXPECT_NE(b.code, 0) << args;
    EXPECT_LT(b.code, 128) << args;
    EXPECT_NE(b.output.find(part), std::string::npos) << b.output;
    EXPECT_FALSE(fs::exists(bad)) << args;
  };
  expect("reconstruct " + in + " --filter nfor2", "unknown filter \"nfor2\"");
  expect("reconstruct " + in + " --param sigma=2", "has no parameter \"sigma\"");
  expect("reconstruct " + in + " --filter gaussian --param sigma=x", "not a number");
  expect("reconstruct " + out("none.exr"), "not found");
  ASSERT_EQ(kiln("render " + cornell + " -D resx=8 -D resy=8 --spp 1 -o " + out("p.exr") +
                 " --png " + out("p.png"))
                .code,
            0);
  expect("reconstruct " + out("p.png"), "has no variance.R/G/B channels");
  std::ofstream(dir / "trunc.exr") << "v/1\x01garbage";
  expect("reconstruct " + out("trunc.exr"), "kiln: error:");
  expect("render " + cornell + " --filter nosuch", "unknown filter");
  const CliResult fused = kiln(
      "render " + cornell + " -D resx=16 -D resy=16 --spp 4 --filter auto -o " + out("fused.exr"));
  ASSERT_EQ(fused.code, 0) << fused.output;
  EXPECT_EQ(readImage(out("fused.exr")).metadata.at("kiln:filter"), "auto");
}

TEST_F(Cli, CompareTabulatesMetricsAndChecksSizes) {
  const std::string a = out("a.exr"), b = out("b.exr"), big = out("big.exr"), csv = out("t.csv");
  ASSERT_EQ(kiln("render " + cornell + " -D resx=16 -D resy=16 --spp 4 -o " + a).code, 0);
  ASSERT_EQ(kiln("render " + cornell + " -D resx=16 -D resy=16 --spp 16 -o " + b).code, 0);
  ASSERT_EQ(kiln("render " + cornell + " -D resx=32 -D resy=32 --spp 16 -o " + big).code, 0);
  const CliResult same = kiln("compare --ref " + a + " " + a + " --metric relmse,mae --csv " + csv);
  ASSERT_EQ(same.code, 0) << same.output;
  EXPECT_NE(same.output.find("relmse"), std::string::npos);
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "image,seconds,spp,relmse,mae");
  EXPECT_NE(row.find(",4,0,0"), std::string::npos) << row;  // spp 4, zero error
  const CliResult down = kiln("compare --ref " + big + " " + b);
  EXPECT_EQ(down.code, 0) << down.output;
  EXPECT_NE(down.output.find("box-downsampled by 2"), std::string::npos) << down.output;
  const CliResult bad = kiln("compare --ref " + b + " " + big);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("integer multiple"), std::string::npos) << bad.output;
  const CliResult metric = kiln("compare --ref " + a + " " + b + " --metric flop");
  EXPECT_NE(metric.code, 0);
  EXPECT_NE(metric.output.find("unknown metric \"flop\""), std::string::npos) << metric.output;
}

TEST_F(Cli, HelpListsCommandsAndOptions) {
  const CliResult top = kiln("--help");
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.output.find("render"), std::string::npos);
  EXPECT_NE(top.output.find("bench"), std::string::npos);
  EXPECT_NE(top.output.find("reconstruct"), std::string::npos);
  EXPECT_NE(top.output.find("compare"), std::string::npos);
  EXPECT_NE(top.output.find("adapt"), std::string::npos);
  const CliResult adapt = kiln("adapt --help");
  EXPECT_EQ(adapt.code, 0);
  for (const char* opt :
       {"--budget", "--adaptive-error", "--filter", "--error-map", "--max-spp-factor",
        "--min-spp-fraction", "--smooth", "--dilate", "--clamp-quantile"})
    EXPECT_NE(adapt.output.find(opt), std::string::npos) << opt;
  const CliResult render = kiln("render --help");
  EXPECT_EQ(render.code, 0);
  for (const char* opt :
       {"--spp", "--integrator", "--threads", "--seed", "-D", "--rfilter", "--time-limit", "--png",
        "--samples", "--adaptive", "--budget", "--target-error", "--sample-map", "--accumulate"})
    EXPECT_NE(render.output.find(opt), std::string::npos) << opt;
}

// OpenImageIO (some 250 libraries, a third of a second to load) is not linked
// into kiln: the dynamic linker's own trace lists what starts with it, and
// LD_DEBUG's shows the image-formats module loaded only by a command that
// reads a PNG, never by a render that writes EXR and PNG.
TEST_F(Cli, StartsWithoutOpenImageIOAndLoadsItOnlyForOtherFormats) {
  const CliResult linked = kiln("--help", "LD_TRACE_LOADED_OBJECTS=1");
  EXPECT_NE(linked.output.find("libOpenEXR"), std::string::npos) << linked.output;
  EXPECT_EQ(linked.output.find("libOpenImageIO"), std::string::npos) << linked.output;
  const std::string exr = out("a.exr"), png = out("a.png");
  const CliResult render =
      kiln("render " + cornell + " -D resx=16 -D resy=16 --spp 2 -q -o " + exr + " --png " + png,
           "LD_DEBUG=files");
  ASSERT_EQ(render.code, 0) << render.output;
  EXPECT_EQ(render.output.find("kiln_image_formats.so"), std::string::npos) << render.output;
  const CliResult compare = kiln("compare --ref " + png + " " + exr, "LD_DEBUG=files");
  EXPECT_EQ(compare.code, 0) << compare.output;
  EXPECT_NE(compare.output.find("kiln_image_formats.so"), std::string::npos);
}

// --exr-compression changes how the EXRs are stored, not what they hold: a
// render and its reconstruction written with each compression read back
// (through OpenImageIO) as the ZIP-written files' pixels, and name their
// compression; reconstructing each of those renders gives the ZIP render's
// output (ZIP and ZIPS inputs are read block by block into the filter and
// again for the channels passed through, the others whole); an unknown name
// is refused.
TEST_F(Cli, ExrCompressionChangesTheFileNotThePixels) {
  auto pixelsOf = [](const std::string& path, std::string& compression) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << path;
    if (!in) return std::vector<float>{};
    compression = in->spec().get_string_attribute("compression");
    std::vector<float> px(size_t(in->spec().image_pixels()) * in->spec().nchannels);
    EXPECT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    return px;
  };
  const std::string base = cornell + " -D resx=24 -D resy=16 --spp 4 -q";
  std::string zip, got;
  ASSERT_EQ(kiln("render " + base + " -o " + out("zip.exr")).code, 0);
  ASSERT_EQ(kiln("reconstruct " + out("zip.exr") + " -q -o " + out("zip-f.exr")).code, 0);
  const std::vector<float> film = pixelsOf(out("zip.exr"), zip);
  const std::vector<float> filtered = pixelsOf(out("zip-f.exr"), got);
  EXPECT_EQ(zip, "zip");
  for (const std::string c : {"zips", "piz", "rle", "none"}) {
    const CliResult r =
        kiln("render " + base + " --exr-compression " + c + " -o " + out(c + ".exr"));
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(pixelsOf(out(c + ".exr"), got), film) << c;
    EXPECT_EQ(got, c);
    ASSERT_EQ(kiln("reconstruct " + out("zip.exr") + " -q --exr-compression " + c + " -o " +
                   out(c + "-f.exr"))
                  .code,
              0);
    EXPECT_EQ(pixelsOf(out(c + "-f.exr"), got), filtered) << c;
    EXPECT_EQ(got, c);
    ASSERT_EQ(kiln("reconstruct " + out(c + ".exr") + " -q -o " + out(c + "-in-f.exr")).code, 0);
    EXPECT_EQ(pixelsOf(out(c + "-in-f.exr"), got), filtered) << c << " input";
  }
  const CliResult bad = kiln("render " + base + " --exr-compression dwaa -o " + out("x.exr"));
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("--exr-compression"), std::string::npos) << bad.output;
}

// The default film EXR leaves out the rest's mean and halves, which no stage
// reads (they are the colour's less the emission's); --aovs all writes them.
// Every other channel, and what a filter makes of the file, is the same.
TEST_F(Cli, AovsAllAddsOnlyTheDerivableRestChannels) {
  auto channelsOf = [](const std::string& path) {
    std::map<std::string, std::vector<float>> planes;
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << path;
    if (!in) return planes;
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> px(size_t(spec.image_pixels()) * spec.nchannels);
    EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    for (int c = 0; c < spec.nchannels; ++c)
      for (size_t i = 0; i < size_t(spec.image_pixels()); ++i)
        planes[spec.channelnames[size_t(c)]].push_back(px[i * spec.nchannels + size_t(c)]);
    return planes;
  };
  const std::string base = cornell + " -D resx=24 -D resy=16 --spp 8 -q";
  ASSERT_EQ(kiln("render " + base + " -o " + out("stages.exr")).code, 0);
  const CliResult all = kiln("render " + base + " --aovs all -o " + out("all.exr"));
  ASSERT_EQ(all.code, 0) << all.output;
  const auto s = channelsOf(out("stages.exr")), a = channelsOf(out("all.exr"));
  for (const std::string c : {"R", "G", "B"}) {
    EXPECT_EQ(s.count("rest." + c), 0u) << c;
    EXPECT_EQ(s.count("restHalfA." + c), 0u) << c;
    EXPECT_EQ(s.count("restHalfB." + c), 0u) << c;
    EXPECT_EQ(s.count("restVariance." + c), 1u) << c;
    ASSERT_EQ(a.count("rest." + c), 1u) << c;
    ASSERT_EQ(a.count("restHalfA." + c), 1u) << c;
    struct Layers {
      const char *colour, *emission, *rest;
    };
    for (const Layers& l :
         {Layers{"", "emission.", "rest."}, Layers{"halfA.", "emissionHalfA.", "restHalfA."},
          Layers{"halfB.", "emissionHalfB.", "restHalfB."}}) {
      const std::vector<float>&colour = a.at(l.colour + c), &emission = a.at(l.emission + c),
            &rest = a.at(l.rest + c);
      for (size_t i = 0; i < colour.size(); ++i)
        EXPECT_NEAR(rest[i], colour[i] - emission[i], 1e-6 * (1 + std::abs(colour[i])))
            << l.rest << c << " " << i;
    }
  }
  EXPECT_EQ(a.size(), s.size() + 9);
  for (const auto& [name, plane] : s) {
    ASSERT_EQ(a.count(name), 1u) << name;
    EXPECT_EQ(a.at(name), plane) << name;
  }
  for (const std::string f : {"auto", "nlmeans"}) {
    ASSERT_EQ(kiln("reconstruct " + out("stages.exr") + " --filter " + f + " -q -o " +
                   out("stages-f.exr"))
                  .code,
              0);
    ASSERT_EQ(kiln("reconstruct " + out("all.exr") + " --filter " + f + " -q --aovs all -o " +
                   out("all-f.exr"))
                  .code,
              0);
    const auto sf = channelsOf(out("stages-f.exr")), af = channelsOf(out("all-f.exr"));
    for (const std::string c : {"R", "G", "B", "error.R", "error.G", "error.B"})
      EXPECT_EQ(sf.at(c), af.at(c)) << f << " " << c;
    EXPECT_EQ(af.count("restHalfB.G"), 1u) << f;
  }
  // A reconstruction keeps its input's channels, but for the rest's unless
  // --aovs all.
  ASSERT_EQ(kiln("reconstruct " + out("all.exr") + " --filter box -q -o " + out("all-s.exr")).code,
            0);
  const auto reduced = channelsOf(out("all-s.exr"));
  EXPECT_EQ(reduced.count("rest.R"), 0u);
  EXPECT_EQ(reduced.count("restHalfA.B"), 0u);
  EXPECT_EQ(reduced.count("restVariance.R"), 1u);
  EXPECT_EQ(reduced.count("emissionHalfA.R"), 1u);
  const CliResult bad = kiln("render " + base + " --aovs some -o " + out("x.exr"));
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("--aovs"), std::string::npos) << bad.output;
}

// `kiln bench mitsuba` by Mitsuba's rule: a sky of radiance 0.5 against a
// reference of 0.5 passes, against one of 0.51 fails (its variance image is
// zero, floored at 1e-4 as Mitsuba floors it: z = 0.01 sqrt(spp / 1e-4));
// an unknown plugin is refused and named; a scene without its reference
// says so.
TEST_F(Cli, BenchMitsubaJudgesByMitsubasRenderTest) {
  const std::filesystem::path root = out("mts");
  for (const char* dir : {"sky", "bad", "noref"})
    std::filesystem::create_directories(root / dir / "refs");
  const std::string scene = R"(<scene version="3.0.0"><integrator type="direct"/>
<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="8"/>
<integer name="height" value="8"/><rfilter type="box"/></film></sensor>
<emitter type="constant"><rgb name="radiance" value="0.5"/></emitter></scene>)";
  for (const char* dir : {"sky", "noref"}) {
    std::ofstream(root / dir / "test_sky_direct.xml") << scene;
    std::ofstream(root / dir / "test_dim_direct.xml") << scene;
  }
  std::ofstream(root / "bad" / "test_cyl_path.xml")
      << R"(<scene version="3.0.0"><shape type="cylinder"/></scene>)";
  std::ofstream(root / "bad" / "refs" / "test_cyl_ref_rgb.exr") << "x";
  std::ofstream(root / "bad" / "refs" / "test_cyl_ref_rgb_var.exr") << "x";
  auto image = [&](float v, const std::string& name) {
    writeImageEXR(std::vector<float>(8 * 8 * 3, v), 8, 8, {"R", "G", "B"},
                  (root / "sky" / "refs" / name).string(), {});
  };
  image(0.5f, "test_sky_ref_rgb.exr");
  image(0.51f, "test_dim_ref_rgb.exr");
  image(0, "test_sky_ref_rgb_var.exr");
  image(0, "test_dim_ref_rgb_var.exr");
  const CliResult r = kiln("bench mitsuba --threads 2 --budget 6400 --scenes " + root.string());
  ASSERT_EQ(r.code, 0) << r.output;
  auto line = [&](const std::string& name) {
    const size_t at = r.output.find(name);
    return at == std::string::npos ? std::string()
                                   : r.output.substr(at, r.output.find('\n', at) - at);
  };
  EXPECT_NE(line("sky/test_sky_direct.xml").find(" pass "), std::string::npos) << r.output;
  EXPECT_NE(line("sky/test_dim_direct.xml").find(" FAIL "), std::string::npos) << r.output;
  EXPECT_NE(line("bad/test_cyl_path.xml").find("unknown shape type \"cylinder\""),
            std::string::npos)
      << r.output;
  EXPECT_NE(line("noref/test_sky_direct.xml").find("no RGB reference"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("3 of 5 scenes have an RGB reference; Kiln renders 2 of them, 1 pass"),
            std::string::npos)
      << r.output;
}

// --record writes what the bench printed, headed by the command, and the
// bench still prints it; an unwritable record fails before the bench runs.
TEST_F(Cli, BenchRecordWritesWhatItPrintsWithTheCommand) {
  const std::string page = out("rays.md");
  const CliResult r =
      kiln("bench rays " + cornell +
           " -D resx=16 -D resy=16 --spp 1 --rays 4096 --threads 2 --record " + page);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("ratio b/a"), std::string::npos) << r.output;
  std::ifstream in(page);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("# `kiln bench rays "), std::string::npos) << text;
  EXPECT_NE(text.find("--record " + page), std::string::npos) << text;
  EXPECT_NE(text.find("ratio b/a"), std::string::npos) << text;
  const CliResult bad = kiln("bench rays " + cornell + " --record " + out("no/such/dir/x.md"));
  EXPECT_NE(bad.code, 0);
  EXPECT_EQ(bad.output.find("ratio b/a"), std::string::npos) << bad.output;
}

// The speed bench times whole kiln processes and reports every figure it
// promises (their values are the bench's to print, not the test's), and
// leaves none of its runs' files behind.
TEST_F(Cli, BenchSpeedReportsEveryFigure) {
  const std::string folder = out("speed");
  const CliResult r = kiln("bench speed " + cornell +
                           " -D resx=16 -D resy=16 --reference-spp 64 --spp 2 --side 128 "
                           "--repeats 1 --threads 2 --folder " +
                           folder);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* s :
       {"kiln --help", "64x64 at 1 spp", "bytes per pixel", "of it rendering", "of it filtering"})
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  for (const std::string& s : samplerNames())
    EXPECT_NE(r.output.find("  " + s + " "), std::string::npos) << s << "\n" << r.output;
  // Cycles' row where Blender is installed, else the reason it did not run.
  const bool blender = std::system("command -v blender >/dev/null 2>&1") == 0;
  EXPECT_NE(r.output.find(blender ? "  cycles   " : "  cycles: not run (cannot start blender"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::is_empty(folder)) << "the runs' files were left in " << folder;
}

// The filters bench reports every filter, and says how to run Open Image
// Denoise beside them when its network is not given; a missing folder for
// it is refused before anything renders.
TEST_F(Cli, BenchFiltersReportsEveryFilterAndWhetherOidnRan) {
  const std::string env = "env -u OIDN_TRAINING -u OIDN_WEIGHTS";
  const CliResult r = kiln("bench filters " + cornell +
                               " -D resx=16 -D resy=16 --reference-spp 64 --spp 2 --seeds 1 "
                               "--threads 2 --reference " +
                               out("ref.exr"),
                           env);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const std::string& f : filterNames()) {
    if (f == "box") continue;
    EXPECT_NE(r.output.find("\n" + f + " "), std::string::npos) << f << r.output;
  }
  EXPECT_NE(r.output.find("oidn: not run (give --oidn-training and --oidn-weights"),
            std::string::npos)
      << r.output;
  const CliResult bad = kiln("bench filters " + cornell + " --oidn-training " + out("nowhere") +
                                 " --oidn-weights " + out("nothing.tza"),
                             env);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("nowhere"), std::string::npos) << bad.output;
}

// The adaptive bench over several seeds prints each method's mean relMSE
// with its min and max: one of them is seed 1's alone, and with two seeds
// the mean is their midpoint (to the printed digits).
TEST_F(Cli, BenchAdaptiveAveragesItsMethodsOverTheSeeds) {
  auto uniformRow = [&](int seeds) {
    const CliResult r =
        kiln("bench adaptive " + cornell +
             " -D resx=16 -D resy=16 --reference-spp 64 --spp 4 --estimators variance "
             "--filter box --threads 2 --reference " +
             out("ref.exr") + " --seeds " + std::to_string(seeds));
    EXPECT_EQ(r.code, 0) << r.output;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
      std::istringstream row(line);
      int spp = 0;
      std::string method;
      std::vector<double> values;
      if (!(row >> spp >> method) || method != "uniform") continue;
      for (double v; row >> v;) values.push_back(v);
      return std::make_pair(values, r.output);
    }
    ADD_FAILURE() << "no uniform row\n" << r.output;
    return std::make_pair(std::vector<double>{}, r.output);
  };
  const auto [one, oneText] = uniformRow(1);
  const auto [two, twoText] = uniformRow(2);
  ASSERT_GE(one.size(), 1u) << oneText;
  ASSERT_GE(two.size(), 3u) << twoText;
  EXPECT_NE(twoText.find("means over seeds 1-2"), std::string::npos) << twoText;
  const double mean = two[0], lo = two[1], hi = two[2];
  EXPECT_LT(lo, hi) << twoText;
  EXPECT_TRUE(std::abs(lo - one[0]) <= 1e-3 * one[0] || std::abs(hi - one[0]) <= 1e-3 * one[0])
      << oneText << twoText;
  EXPECT_NEAR(mean, 0.5 * (lo + hi), 1e-3 * mean) << twoText;
}

// The consistency bench reports every filter with a verdict, and refuses
// budgets out of order before rendering anything.
TEST_F(Cli, BenchConsistencyGivesEveryFilterAVerdict) {
  const std::string scene = std::string(KILN_SOURCE_DIR) + "/data/hard-features.xml";
  const CliResult r = kiln("bench consistency " + scene + " -D res=16 --spp 4,8 --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"gaussian", "bilateral", "nlmeans", "atrous", "nfor", "auto"})
    EXPECT_NE(r.output.find(std::string(f) + " " + std::string(10 - std::strlen(f), ' ') +
                            "whole image: "),
              std::string::npos)
        << f << "\n"
        << r.output;
  const CliResult bad = kiln("bench consistency " + scene + " -D res=16 --spp 8,4");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("ascending"), std::string::npos) << bad.output;
}

// Every stage reads an EXR holding NaN, Inf and negative values without
// writing a non-finite pixel: the filters and the adaptive estimates replace
// them by 0 with a warning, compare counts them in an image and refuses them
// in the reference, and continuing a render refuses the file.
TEST_F(Cli, NoStageWritesANonFinitePixelFromBadInput) {
  const std::string good = out("good.exr"), bad = out("bad.exr");
  ASSERT_EQ(kiln("render " + cornell + " -D resx=16 -D resy=16 --spp 4 -q -o " + good).code, 0);
  Image img = readImage(good);
  auto set = [&](const char* ch, int x, int y, float v) {
    img.data[(size_t(y) * img.width + x) * img.channels.size() + size_t(img.channel(ch))] = v;
  };
  set("R", 1, 1, std::nanf(""));
  set("G", 4, 4, INFINITY);
  set("B", 6, 2, -1.f);
  set("variance.R", 2, 5, std::nanf(""));
  set("halfA.G", 3, 3, -INFINITY);
  set("emission.B", 7, 7, std::nanf(""));
  RenderMetadata meta;
  for (const auto& [k, v] : img.metadata) meta.strings[k] = v;
  writeImageEXR(img.data, img.width, img.height, img.channels, bad, meta);
  auto expectFinite = [](const std::string& path) {
    const Image o = readImage(path);
    for (size_t i = 0; i < o.data.size(); ++i)
      ASSERT_TRUE(std::isfinite(o.data[i]))
          << path << ": channel " << o.channels[i % o.channels.size()];
  };
  for (const char* f : {"box", "gaussian", "bilateral", "nlmeans", "atrous", "nfor", "auto"}) {
    const std::string o = out(std::string("f-") + f + ".exr");
    const CliResult r = kiln("reconstruct " + bad + " --filter " + f + " -q -o " + o);
    ASSERT_EQ(r.code, 0) << f << "\n" << r.output;
    EXPECT_NE(r.output.find("NaN, infinite or negative input values were replaced by 0"),
              std::string::npos)
        << f << "\n"
        << r.output;
    expectFinite(o);
  }
  for (const char* e : {"variance", "halves", "filtered"}) {
    const std::string m = out(std::string("map-") + e + ".exr");
    const CliResult r = kiln("adapt " + bad + " --budget 8 --adaptive-error " + e + " -o " + m);
    ASSERT_EQ(r.code, 0) << e << "\n" << r.output;
    EXPECT_NE(r.output.find("replaced by 0"), std::string::npos) << e << "\n" << r.output;
    expectFinite(m);
  }
  const CliResult asImage = kiln("compare --ref " + good + " " + bad);
  EXPECT_EQ(asImage.code, 0) << asImage.output;
  EXPECT_NE(asImage.output.find("non-finite values, counted as"), std::string::npos);
  const CliResult asRef = kiln("compare --ref " + bad + " " + good);
  EXPECT_NE(asRef.code, 0);
  EXPECT_NE(asRef.output.find("the reference has 2 NaN or infinite values"), std::string::npos)
      << asRef.output;
  const CliResult resumed =
      kiln("render " + cornell + " -D resx=16 -D resy=16 --spp 4 --accumulate " + bad + " -o " +
           out("acc.exr"));
  EXPECT_NE(resumed.code, 0);
  EXPECT_NE(resumed.output.find("the file is corrupt"), std::string::npos) << resumed.output;
  EXPECT_FALSE(fs::exists(out("acc.exr")));
}

#if !defined(__SANITIZE_ADDRESS__)
// Peak resident memory of `kiln ARGS...` in bytes.
double peakBytesOf(const std::vector<std::string>& args) {
  const pid_t pid = spawnKiln(args);
  int status = 0;
  rusage usage{};
  if (pid <= 0 || wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0)
    return -1;
  return double(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
}
#endif

// The issue's measure of a film's memory: the peak RSS of a large render
// minus a small one's, per pixel of difference, file output included. A
// plain render keeps its pixels' records, not their sums (README.md).
TEST_F(Cli, APlainRenderTakesItsRecordsMemoryNotTheSums) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow memory is part of every RSS";
#else
  const auto peak = [&](int side) {
    return peakBytesOf({"render", cornell, "-D", "resx=" + std::to_string(side), "-D",
                        "resy=" + std::to_string(side), "-D", "max_depth=2", "--spp", "1",
                        "--threads", "2", "-o", out("m" + std::to_string(side) + ".exr")});
  };
  const double small = peak(64), large = peak(1024);
  ASSERT_GT(small, 0);
  ASSERT_GT(large, 0);
  const double perPixel = (large - small) / (1024.0 * 1024 - 64.0 * 64);
  // The records and the rejected counts, and a margin for what else grows
  // with the image (the writer's rows, the tiles' blocks): well below the
  // exact film's Film::kBytesPerPixel, which a film that kept its sums takes.
  const double records = double(Film::retiringBytesPerPixel(filmRecordFormat().channels));
  EXPECT_LT(perPixel, records + 64) << "records " << records;
  EXPECT_LT(records + 64, double(Film::kBytesPerPixel));
  std::ifstream in(std::string(KILN_SOURCE_DIR) + "/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string claim = std::to_string(filmRecordFormat().channels * 4) + " bytes a pixel";
  EXPECT_NE(readme.find(claim), std::string::npos) << "README.md lacks: " << claim;
#endif
}

}  // namespace
}  // namespace kiln::test
