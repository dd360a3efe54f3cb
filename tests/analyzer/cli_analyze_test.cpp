// drumbeat-analyze end to end (fork/exec through std::system): the JSON numbers of the file
// subcommands against values computed here from the synthetic run's chosen inputs, and the
// exit code 2 with one clear line for bad input. Needs bin/drumbeat-analyze (built first:
// tests/scripts/cli_analyze.cmake adds the dependency).
#include "cli_process.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "file_test_runs.hpp"
#include "test_paths.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <hdf5.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>

using namespace drumbeat;
using drumbeat::test::Cell;

namespace {

using Result = test::CliResult;
using test::slurp;

const std::filesystem::path& dir() {
    static const auto d = test::shared_temp_dir("cli-analyze");
    return d;
}

std::string known() {
    static const auto path = [] {
        const auto p = dir() / "known.h5";
        test::write_known_run(p);
        return p.string();
    }();
    return path;
}

Result analyze(const std::string& args) {
    return test::run_analyze(dir(), args);
}

nlohmann::json json_of(const std::string& args) {
    const auto r = analyze(args);
    INFO(args << "\nstderr: " << r.err);
    REQUIRE(r.rc == 0);
    return nlohmann::json::parse(r.out);
}

void expect_bad(const std::string& args, const std::string& word) {
    const auto r = analyze(args);
    INFO(args << "\nstderr: " << r.err);
    CHECK(r.rc == 2);
    CHECK(r.err.rfind("drumbeat-analyze: error: ", 0) == 0);
    CHECK(r.err.find(word) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
}

double e_cells(const std::function<bool(Cell)>& in) {
    return test::chosen_energy(1, in);
}

} // namespace

TEST_CASE("CLI rrte prints the docs/DESIGN.md §7 JSON with the known numbers", "[integration]") {
    const auto j = json_of("rrte " + known() + " --grid 20 --window 0.2:0.6 --normalize none");
    CHECK(j["grid"]["n"] == 20);
    CHECK(j["grid"]["axial"] == 10);
    CHECK(j["window"][0] == 0.2);
    CHECK(j["window"][1] == 0.6);
    CHECK(j["pairs"] == nlohmann::json::array({"abrasive-media"}));
    CHECK(j["events"] == 380);
    const double e = e_cells([](Cell) { return true; });
    CHECK(j["energy"].get<double>() == Approx(e).epsilon(1e-12));
    CHECK(j["total_rrte"].get<double>() == Approx(e / (6 * 0.4)).epsilon(1e-12));
    CHECK(j["normalize"] == "none");
    CHECK(j["time_norm"] == "duration");
    CHECK(j["radial"][10][11].get<double>() == Approx(50 * 5e-4 / 0.4).epsilon(1e-6));
    CHECK(j["axial"][10][5].get<double>() == Approx((200 * 2e-3 + 50 * 5e-4) / 0.4).epsilon(1e-6));

    // Default normalisation (region): empty cells are null; frames normalisation divides by F.
    const auto r = json_of("rrte " + known() + " --window 0.2:0.6 --time-norm frames");
    CHECK(r["radial"][0][0].is_null());
    CHECK(r["radial"][3][4].get<double>() == Approx(100 * 1e-3 / (2 * 4)).epsilon(1e-6));
    CHECK(r["time_norm"] == "frames");
}

TEST_CASE("CLI rrte: several grids and windows give an array, pairs filter", "[integration]") {
    const auto j = json_of("rrte " + known() +
                           " --grid 10 --grid 20x20x5 --window 0.2:0.4 --window 0.4:0.6 "
                           "--normalize none --pairs media-wall,abrasive-media");
    REQUIRE(j.is_array());
    REQUIRE(j.size() == 4);
    CHECK(j[2]["grid"]["axial"] == 5);
    CHECK(j[0]["grid"]["axial"] == 5); // N' = round(0.1 * 10 / 0.2)
    const double e = e_cells([](Cell) { return true; }) + 40 * 1.0;
    CHECK(j[0]["energy"].get<double>() + j[1]["energy"].get<double>() == Approx(e).epsilon(1e-9));
    CHECK(j[0]["events"].get<int>() + j[1]["events"].get<int>() == 420);
}

TEST_CASE("CLI rrte CSV and HDF5 outputs", "[integration]") {
    const auto r = analyze("rrte " + known() + " --window 0.2:0.6 --normalize none --format csv");
    REQUIRE(r.rc == 0);
    CHECK(r.out.rfind("grid,window,map,i,j_or_z,value\n", 0) == 0);
    // 400 radial + 200 axial rows + header.
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 601);
    CHECK(r.out.find("20x20x10,0.2:0.6,radial,10,11,0.0625") != std::string::npos);

    const auto h5 = dir() / "maps.h5";
    const auto h = analyze("rrte " + known() +
                           " --window 0.2:0.6 --normalize none --format h5 "
                           "--out " +
                           h5.string());
    REQUIRE(h.rc == 0);
    const hid_t f = H5Fopen(h5.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t d = H5Dopen2(f, "/rrte/000/axial", H5P_DEFAULT);
    REQUIRE(d >= 0);
    std::vector<double> axial(200);
    REQUIRE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, axial.data()) >= 0);
    CHECK(axial[10 * 10 + 5] == Approx((200 * 2e-3 + 50 * 5e-4) / 0.4).epsilon(1e-6));
    H5Dclose(d);

    // The 3-D field, (z, j, i) order: each chosen abrasive-media cell holds its events'
    // energy, the particle cells their one particle, and nothing else holds energy.
    const auto read3 = [&](const char* name, hid_t type, void* out) {
        const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
        REQUIRE(ds >= 0);
        REQUIRE(H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) >= 0);
        H5Dclose(ds);
    };
    std::vector<double> energy(10 * 20 * 20);
    std::vector<double> particles(energy.size());
    std::vector<double> rrte(energy.size());
    std::vector<std::uint64_t> events(energy.size());
    read3("/rrte/000/cells/energy", H5T_NATIVE_DOUBLE, energy.data());
    read3("/rrte/000/cells/particles", H5T_NATIVE_DOUBLE, particles.data());
    read3("/rrte/000/cells/rrte", H5T_NATIVE_DOUBLE, rrte.data());
    read3("/rrte/000/cells/events", H5T_NATIVE_UINT64, events.data());
    const auto at = [](test::Cell c) {
        return static_cast<std::size_t>((c.k * 20 + c.j) * 20 + c.i);
    };
    double want_total = 0.0;
    for (const auto& c : test::chosen()) {
        if (c.pair != 1) {
            continue;
        }
        INFO("cell " << c.cell.i << " " << c.cell.j << " " << c.cell.k);
        CHECK(energy[at(c.cell)] == Approx(c.count * static_cast<double>(c.energy)).epsilon(1e-6));
        CHECK(events[at(c.cell)] == static_cast<std::uint64_t>(c.count));
        CHECK(rrte[at(c.cell)] == Approx(energy[at(c.cell)] / 0.4).epsilon(1e-12));
        want_total += c.count * static_cast<double>(c.energy);
    }
    double total = 0.0;
    double placed = 0.0;
    for (std::size_t m = 0; m < energy.size(); ++m) {
        total += energy[m];
        placed += particles[m];
    }
    CHECK(total == Approx(want_total).epsilon(1e-6));
    CHECK(placed == Approx(6.0)); // four frames in [0.2, 0.6), six particles in each
    CHECK(particles[at({15, 2, 0})] == Approx(1.0));
    H5Fclose(f);
    // Its ParaView description names the cells on the drum's bounding box.
    const std::string xmf = slurp(dir() / "maps.xmf");
    CHECK(xmf.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"11 21 21\"") != std::string::npos);
    CHECK(xmf.find(">0 -0.10000000000000001 -0.10000000000000001<") != std::string::npos);
    CHECK(xmf.find(">maps.h5:/rrte/000/cells/rrte<") != std::string::npos);
    expect_bad("rrte " + known() + " --format h5 --out " + (dir() / "maps.xmf").string(),
               "sidecar");
}

namespace {

double h5_attr(hid_t obj, const char* name) {
    const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    REQUIRE(a >= 0);
    double v = 0;
    REQUIRE(H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0);
    H5Aclose(a);
    return v;
}

} // namespace

TEST_CASE("CLI --format h5 writes the JSON result as an HDF5 tree", "[integration]") {
    const auto json = json_of("si " + known());
    const auto h5 = dir() / "si.h5";
    REQUIRE(analyze("si " + known() + " --format h5 --out " + h5.string()).rc == 0);
    const hid_t f = H5Fopen(h5.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    CHECK(h5_attr(f, "repeats") == json["repeats"].get<double>());
    REQUIRE(json["frames"].size() == 10);
    for (std::size_t k = 0; k < json["frames"].size(); ++k) {
        const auto& fr = json["frames"][k];
        const std::string name = fmt::format("frames/{:03}", k);
        const hid_t g = H5Gopen2(f, name.c_str(), H5P_DEFAULT);
        REQUIRE(g >= 0);
        CHECK(h5_attr(g, "time") == fr["time"].get<double>());
        if (fr["si"].is_null()) {
            CHECK(std::isnan(h5_attr(g, "si")));
        } else {
            CHECK(h5_attr(g, "si") == fr["si"].get<double>());
        }
        // The axial media-fraction profile is a dataset, null -> NaN.
        const hid_t d = H5Dopen2(g, "media_fraction", H5P_DEFAULT);
        REQUIRE(d >= 0);
        std::vector<double> phi(fr["media_fraction"].size());
        REQUIRE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, phi.data()) >= 0);
        for (std::size_t z = 0; z < phi.size(); ++z) {
            const auto& want = fr["media_fraction"][z];
            CHECK((want.is_null() ? std::isnan(phi[z]) : phi[z] == want.get<double>()));
        }
        H5Dclose(d);
        H5Gclose(g);
    }
    H5Fclose(f);
    expect_bad("si " + known() + " --format h5", "--out");
}

TEST_CASE("CLI spectrum restricted to a region of cells", "[integration]") {
    // Grid 20 of the known run: cell (10, 10, 5) holds the 200 abrasive-media events of 2e-3 J
    // in [0.2, 0.6); cell (10, 11, 5) the 50 of 5e-4 J. Bins [1e-6, 1e-5, ..., 1).
    const std::string base =
        "spectrum " + known() + " --grid 20 --window 0.2:0.6 --bins 6 --emin 1e-6 --emax 1";
    const auto one = json_of(base + " --cells 10:11,10:11,5:6");
    const auto& counts = one["histograms"][0]["counts"];
    CHECK(counts[3] == 200);
    CHECK(counts[2] == 0);
    CHECK(one["region"]["cell_count"] == 1);
    const auto two = json_of(base + " --cells 10:11,10:12,*");
    CHECK(two["histograms"][0]["counts"][3] == 200);
    CHECK(two["histograms"][0]["counts"][2] == 50);
    CHECK(two["region"]["cell_count"] == 2 * 10);
    expect_bad(base + " --cells 10:11,10:12", "I0:I1,J0:J1,K0:K1");
    expect_bad(base + " --cells 10:11,10:12,5:30", "0 <= A < B <= 10");
}

TEST_CASE("CLI rrte warns about windows the run cannot resolve", "[integration]") {
    // The known run has frames every 0.1 s and a segment interval of 0.01 s.
    const auto r = analyze("rrte " + known() + " --window 0.21:0.215");
    INFO(r.err);
    REQUIRE(r.rc == 0);
    CHECK(r.err.find("warning: window [0.21, 0.215) is 0.005 s long, shorter than the run's "
                     "segment interval 0.01 s") != std::string::npos);
    CHECK(r.err.find("warning: window [0.21, 0.215) holds no frame (frames every 0.1 s)") !=
          std::string::npos);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["radial"][3][4].is_null()); // every value undefined without frames
    // With the run normalisation the maps are defined and only the length warning remains.
    const auto run = analyze("rrte " + known() + " --window 0.21:0.215 --normalize run");
    CHECK(run.rc == 0);
    CHECK(run.err.find("holds no frame") == std::string::npos);
    CHECK(run.err.find("shorter than the run's segment interval") != std::string::npos);
    // A window of several segment intervals holding frames: no warning.
    const auto fine = analyze("rrte " + known() + " --window 0.2:0.6");
    CHECK(fine.err.find("window") == std::string::npos);
}

TEST_CASE("CLI info, spectrum, compare, si, lacey, timeseries", "[integration]") {
    const auto info = json_of("info " + known());
    CHECK(info["run_id"] == "c0ffee");
    CHECK(info["scene"] == "known-answers");
    CHECK(info["particles"] == 6);
    CHECK(info["events"] == 6421);
    CHECK(info["pairs"][1]["name"] == "abrasive-media");
    CHECK(info["pairs"][1]["events"] == 6001 + 380);
    CHECK(info["pairs"][3]["events"] == 40);
    CHECK(info["frames"]["count"] == 10);
    CHECK(info["complete"] == true);
    CHECK(info["schema_version"] == 1);

    // Bins [1e-6, 1e-5, …, 1): 1e-3 and 2e-3 J in bin 3, 5e-4 and 7e-4 J in bin 2.
    const auto sp = json_of("spectrum " + known() +
                            " --window 0.2:0.6 --bins 6 --emin 1e-6 --emax 1 --estimator mc "
                            "--samples 400 --seed 3");
    const auto& counts = sp["histograms"][0]["counts"];
    CHECK(counts[3] == 300);
    CHECK(counts[2] == 80);
    const auto& mc = sp["monte_carlo"];
    const double exact = e_cells([](Cell) { return true; });
    CHECK(mc["exact"].get<double>() == Approx(exact).epsilon(1e-9));
    CHECK(std::fabs(mc["estimate"].get<double>() - exact) <=
          4 * mc["standard_error"].get<double>() + 1e-12);

    const auto cmp =
        json_of("compare " + known() + " --window 0.2:0.4 --window 0.4:0.6 --normalize none");
    REQUIRE(cmp["entries"].size() == 2);
    REQUIRE(cmp["differences"].size() == 1);
    const auto& e0 = cmp["entries"][0]["radial"];
    const auto& e1 = cmp["entries"][1]["radial"];
    const auto& dr = cmp["differences"][0]["radial"];
    for (int i = 0; i < 20; ++i) {
        for (int jj = 0; jj < 20; ++jj) {
            CHECK(dr[i][jj].get<double>() ==
                  Approx(e1[i][jj].get<double>() - e0[i][jj].get<double>()).margin(1e-15));
        }
    }
    const auto cmpr = json_of("compare " + known() + " --window 0.2:0.4 --window 0.4:0.6");
    CHECK(cmpr["differences"][0]["radial"][0][0].is_null()); // undefined in both

    const auto si = json_of("si " + known());
    CHECK(si["frames"].size() == 10);
    CHECK(si["frames"][0]["media_fraction"].size() == 10);
    const auto la = json_of("lacey " + known() + " --window 0.2:0.6 --min-particles 1");
    CHECK(la["frames"].size() == 4);
    // Windows [0, .3) [.25, .55) [.5, .8): the middle one holds chosen events only.
    const auto ts = json_of("timeseries " + known() + " --width 0.3 --step 0.25");
    REQUIRE(ts["points"].size() == 3);
    double e_mid = 0.0;
    for (const auto& ev : test::chosen_events()) {
        if (ev.pair == 1 && ev.time >= 0.25 && ev.time < 0.55) {
            e_mid += ev.energy_normal;
        }
    }
    CHECK(ts["points"][1]["energy"].get<double>() == Approx(e_mid).epsilon(1e-9));
    CHECK(ts["points"][1]["total_rrte"].get<double>() == Approx(e_mid / (6 * 0.3)).epsilon(1e-9));
    CHECK(ts["points"][1]["si_time"] == 0.4);
    CHECK(ts["points"][0]["energy"].get<double>() > 1e20);
}

TEST_CASE("CLI si and lacey: the known run's values against a hand calculation", "[integration]") {
    // The known run's six particles (file_test_runs.hpp), grid 20: slabs of 0.01 m, z_c = 0.05 m.
    // Media (r 3 mm, volume 8 v) in slabs 2, 7, 9; abrasive (r 1.5 mm, volume v) in 0, 5, 5.
    // V = 27 v, phi = 8/9; d_k = |(k + 0.5) 0.01 - 0.05|.
    //   L_now = |sum_k (V_Mk - phi V_k) d_k| / V
    //         = |-8/9 0.045 + 8/9 0.025 - 16/9 0.005 + 8/9 0.025 + 8/9 0.045| / 27 = 0.32/243 m
    //   L_seg: media (mean d 0.0317 m against 0.0183 m) take d = 0.045, 0.045, 0.025 -> 0.64/243 m
    const auto si = json_of("si " + known());
    REQUIRE(si["frames"].size() == 10);
    for (const auto& f : si["frames"]) {
        const double l_now = f["l_now"].get<double>();
        const double l_seg = f["l_seg"].get<double>();
        const double l_mix = f["l_mix"].get<double>();
        CHECK(l_now == Approx(0.32 / 243).epsilon(1e-6));
        CHECK(l_seg == Approx(0.64 / 243).epsilon(1e-6));
        CHECK(l_mix >= 0.0);
        CHECK(l_mix < l_seg);
        CHECK(f["si"].get<double>() ==
              Approx(std::clamp((l_now - l_mix) / (l_seg - l_mix), 0.0, 1.0)).margin(1e-12));
        CHECK(f["outer_species"] == "media");
        const auto& phi = f["media_fraction"];
        REQUIRE(phi.size() == 10);
        for (int k = 0; k < 10; ++k) {
            INFO("slab " << k);
            if (k == 2 || k == 7 || k == 9) {
                CHECK(phi[k].get<double>() == 1.0);
            } else if (k == 0 || k == 5) {
                CHECK(phi[k].get<double>() == 0.0);
            } else {
                CHECK(phi[k].is_null());
            }
        }
    }
    // Lacey, every particle alone in its cell (n_min 1, pure cells), weights n_c = 1:
    //   p = 8/9, S^2 = (3 (1/9)^2 + 3 (8/9)^2) / 6 = 195/486, sigma0^2 = p q = 8/81,
    //   W = mean cell volume 4.5 v, sigma_r^2 = p q (p v + q 8 v) / W = 8/81 * 32/81,
    //   M = (sigma0^2 - S^2) / (sigma0^2 - sigma_r^2) = -81/16 (count weights: S^2 > p q).
    //   Each z layer holds one species only (p = 0 or 1, or empty): no index.
    const auto la = json_of("lacey " + known() + " --window 0.2:0.6 --min-particles 1");
    REQUIRE(la["frames"].size() == 4);
    for (const auto& f : la["frames"]) {
        const auto& d = f["drum"];
        CHECK(d["p"].get<double>() == Approx(8.0 / 9).epsilon(1e-6));
        CHECK(d["s2"].get<double>() == Approx(195.0 / 486).epsilon(1e-6));
        CHECK(d["sigma0_2"].get<double>() == Approx(8.0 / 81).epsilon(1e-6));
        CHECK(d["sigmar_2"].get<double>() == Approx(8.0 / 81 * 32 / 81).epsilon(1e-6));
        CHECK(d["index"].get<double>() == Approx(-81.0 / 16).epsilon(1e-6));
        CHECK(d["cells_kept"] == 6);
        REQUIRE(f["sections"].size() == 10);
        for (const auto& sec : f["sections"]) {
            CHECK(sec["index"].is_null());
        }
    }
}

TEST_CASE("CLI bad input: exit 2 with one clear line", "[integration]") {
    const std::string run = known();
    expect_bad("rrte " + run + " --grid 20x", "--grid");
    expect_bad("rrte " + run + " --window 0.5:0.5", "T1 must be greater");
    expect_bad("rrte " + run + " --window 0.5:3", "outside the run");
    // The run spans [0, 1): a window may pass its end by 0.1 % of the span (a run ends at n·Δt,
    // up to Δt/2 short of its duration), not more.
    CHECK(analyze("rrte " + run + " --window 0.5:1.0009").rc == 0);
    expect_bad("rrte " + run + " --window 0.5:1.0011", "outside the run");
    expect_bad("rrte " + run + " --pairs media-glass", "abrasive-media");
    expect_bad("rrte " + run + " --normalize area", "--normalize");
    expect_bad("rrte " + run + " --format xml", "--format");
    expect_bad("rrte " + (dir() / "missing.h5").string(), "missing.h5");
    const auto text = dir() / "not.h5";
    std::ofstream(text) << "not an HDF5 file\n";
    expect_bad("info " + text.string(), "not.h5");
    expect_bad("rrte", "run");
    expect_bad("frobnicate " + run, "frobnicate");
    // Another schema version: rewrite the attribute of a copy.
    const auto v7 = dir() / "v7.h5";
    std::filesystem::copy_file(run, v7, std::filesystem::copy_options::overwrite_existing);
    const hid_t f = H5Fopen(v7.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t g = H5Gopen2(f, "/meta", H5P_DEFAULT);
    REQUIRE(g >= 0);
    const hid_t a = H5Aopen(g, "schema_version", H5P_DEFAULT);
    REQUIRE(a >= 0);
    const std::uint32_t seven = 7;
    REQUIRE(H5Awrite(a, H5T_NATIVE_UINT32, &seven) >= 0);
    H5Aclose(a);
    H5Gclose(g);
    REQUIRE(H5Fclose(f) >= 0);
    expect_bad("rrte " + v7.string(), "version");
    const auto help = analyze("rrte --help");
    CHECK(help.rc == 0);
    CHECK(help.out.find("--normalize") != std::string::npos);
}
