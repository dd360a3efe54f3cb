// ACNN segregation index (docs/PHYSICS.md §7): random labels -> ~0, ideal end/centre bands -> 1,
// mirror z -> L − z leaves SI unchanged, scaling all counts leaves SI unchanged.
// Drum D = 0.2 m, L = 0.4 m; grid N = 10 -> N' = 20 slabs. 600 media (r = 5 mm) and
// 1200 abrasive (r = 2.5 mm) at uniform random positions in the cylinder (seeded here).
#include "drumbeat/analyzer/acnn_index.hpp"
#include "drumbeat/schema/error.hpp"
#include "run_meta_builder.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

using namespace drumbeat;
using namespace drumbeat::analyzer;

namespace {

constexpr double kD = 0.2;
constexpr double kL = 0.4;

struct Config {
    schema::RunMeta meta;
    schema::Frame frame;
};

/// `z_of(media, u)` maps a uniform u to the axial position of a particle of that species.
template <class ZOf>
Config make(std::size_t media, std::size_t abrasive, ZOf z_of, std::uint64_t seed = 5) {
    Config c;
    std::vector<std::uint8_t> species;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t p = 0; p < media + abrasive; ++p) {
        const bool m = p < media;
        species.push_back(m ? 1 : 0);
        const double r = 0.09 * std::sqrt(u(rng));
        const double th = 2.0 * std::numbers::pi * u(rng);
        c.frame.position.push_back(static_cast<float>(r * std::cos(th)));
        c.frame.position.push_back(static_cast<float>(r * std::sin(th)));
        c.frame.position.push_back(static_cast<float>(z_of(m, u(rng))));
    }
    c.frame.velocity.assign(c.frame.position.size(), 0.0f);
    c.meta = test::RunMetaBuilder()
                 .drum(kD, kL)
                 .species({{"abrasive", "abrasive", "ore", 0.005, 2700},
                           {"media", "media", "steel", 0.010, 7800}})
                 .particles(species)
                 .build();
    return c;
}

AcnnOptions options(AcnnMethod method, bool mix_zero = false) {
    AcnnOptions o;
    o.method = method;
    o.grid = GridSpec{GridKind::cartesian, 10, std::nullopt, 0, 0.0};
    o.mix_zero = mix_zero;
    return o;
}

double si(const Config& c, const AcnnOptions& o) {
    return AcnnIndex(c.meta, o).evaluate(c.frame).si.value();
}

/// Media at both ends (|z − L/2| > 0.1 m), abrasive in the centre band.
double ends(bool media, double u) {
    return media ? (u < 0.5 ? 0.1 * 2 * u : 0.3 + 0.1 * (2 * u - 1)) : 0.1 + 0.2 * u;
}
/// Media biased towards the ends: a partly segregated state.
double partial(bool media, double u) {
    return media && u < 0.6 ? ends(true, u / 0.6) : kL * (media ? (u - 0.6) / 0.4 : u);
}

} // namespace

TEST_CASE("ACNN R1 and R2: random labels give SI < 0.1", "[unit]") {
    // On the value before the [0, 1] clip: an error that drives it below 0 (a wrong sign or the
    // wrong reference subtracted) would read SI = 0 after it.
    const auto c = make(600, 1200, [](bool, double u) { return kL * u; });
    for (const auto method : {AcnnMethod::r1, AcnnMethod::r2}) {
        const AcnnResult r = AcnnIndex(c.meta, options(method)).evaluate(c.frame);
        REQUIRE(r.si_unclipped.has_value());
        CHECK(std::abs(*r.si_unclipped) < 0.1);
        CHECK(*r.si_unclipped == Approx((r.l_now - r.l_mix) / (r.l_seg - r.l_mix)));
        CHECK(r.si.value() == std::clamp(*r.si_unclipped, 0.0, 1.0));
    }
}

TEST_CASE("ACNN R1 and R2: ideal end/centre bands give SI = 1, either way round", "[unit]") {
    const auto c = make(600, 1200, ends);
    const AcnnResult r = AcnnIndex(c.meta, options(AcnnMethod::r1)).evaluate(c.frame);
    CHECK(r.si.value() == Approx(1.0).margin(1e-12));
    CHECK(r.si_unclipped.value() == Approx(1.0).margin(1e-12)); // not above 1 either
    CHECK(r.media_outside);
    CHECK(r.l_now == Approx(r.l_seg).epsilon(1e-12));
    // Profile: slabs 0-4 and 15-19 hold only media, 5-14 only abrasive.
    REQUIRE(r.media_fraction.size() == 20);
    CHECK(r.media_fraction[0].value() == 1.0);
    CHECK(r.media_fraction[19].value() == 1.0);
    CHECK(r.media_fraction[10].value() == 0.0);
    CHECK(si(c, options(AcnnMethod::r2)) == Approx(1.0).margin(1e-12));

    const auto inverted = make(600, 1200, [](bool m, double u) { return ends(!m, u); });
    const AcnnResult ri =
        AcnnIndex(inverted.meta, options(AcnnMethod::r1)).evaluate(inverted.frame);
    CHECK(ri.si.value() == Approx(1.0).margin(1e-12));
    CHECK_FALSE(ri.media_outside);
}

TEST_CASE("ACNN: partial segregation lies between, mirror z -> L - z leaves SI unchanged",
          "[unit]") {
    for (const auto method : {AcnnMethod::r1, AcnnMethod::r2}) {
        auto c = make(600, 1200, partial);
        const double s = si(c, options(method));
        // R2 is weak here: abrasive spread everywhere stays near every media particle.
        CHECK(s > (method == AcnnMethod::r1 ? 0.2 : 0.01));
        CHECK(s < 0.9);
        for (std::size_t p = 0; p < c.meta.particles.size(); ++p) {
            c.frame.position[3 * p + 2] = static_cast<float>(kL - c.frame.position[3 * p + 2]);
        }
        CHECK(si(c, options(method)) == Approx(s).margin(1e-6));
    }
}

TEST_CASE("ACNN: invariant to scaling all counts (each particle repeated 3 times)", "[unit]") {
    const auto one = make(300, 600, partial);
    Config three = one;
    for (int rep = 0; rep < 2; ++rep) {
        three.meta.particles.species.insert(three.meta.particles.species.end(),
                                            one.meta.particles.species.begin(),
                                            one.meta.particles.species.end());
        three.meta.particles.radius.insert(three.meta.particles.radius.end(),
                                           one.meta.particles.radius.begin(),
                                           one.meta.particles.radius.end());
        three.frame.position.insert(three.frame.position.end(), one.frame.position.begin(),
                                    one.frame.position.end());
    }
    three.frame.velocity.assign(three.frame.position.size(), 0.0f);
    // With L_mix = 0 the index is exactly scale invariant (R1: volume fractions only).
    CHECK(si(three, options(AcnnMethod::r1, true)) ==
          Approx(si(one, options(AcnnMethod::r1, true))).margin(1e-9));
    // With random relabelling L_mix is a mean of K = 20 draws: equal within 0.05.
    CHECK(si(three, options(AcnnMethod::r1)) ==
          Approx(si(one, options(AcnnMethod::r1))).margin(0.05));
}

TEST_CASE("ACNN: one species only is undefined, bad options throw", "[unit]") {
    const auto c = make(0, 100, [](bool, double u) { return kL * u; });
    CHECK_FALSE(AcnnIndex(c.meta, options(AcnnMethod::r1)).evaluate(c.frame).si.has_value());
    AcnnOptions bad = options(AcnnMethod::r1);
    bad.repeats = 0;
    CHECK_THROWS_AS(AcnnIndex(c.meta, bad), ConfigError);
    AcnnOptions cyl = options(AcnnMethod::r2);
    cyl.grid.kind = GridKind::cylindrical;
    CHECK_THROWS_AS(AcnnIndex(c.meta, cyl), ConfigError);
    const auto j = to_json(AcnnIndex(c.meta, options(AcnnMethod::r1)).evaluate(c.frame));
    CHECK(j.at("si").is_null());
}
