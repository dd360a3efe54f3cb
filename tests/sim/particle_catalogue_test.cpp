// ParticleCatalogue (particle_catalogue.hpp): every particle's species and static values by id,
// from add() or from the arrays of a state in any index order.
#include "drumbeat/schema/error.hpp"
#include "drumbeat/sim/particle_catalogue.hpp"

#include <catch2/catch.hpp>
#include <numbers>

using namespace drumbeat::sim;

TEST_CASE("particle catalogue: a solid sphere's values by id", "[unit]") {
    ParticleCatalogue c;
    const double r = 0.006;
    const double m = 7800.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    c.add(1, r, m);
    c.add(0, 0.003, 1e-3);
    c.add(1, r, m);
    REQUIRE(c.size() == 3);
    CHECK(c.species(0) == 1);
    CHECK(c.species(1) == 0);
    CHECK(c.body(2).radius == r);
    CHECK(c.body(2).mass == m);
    CHECK(c.body(2).inv_mass == Approx(1.0 / m).epsilon(1e-15));
    // I = (2/5) m r² of a solid sphere: for r = 6 mm, m = 7.057 g, I = 1.0162e-7 kg m²
    CHECK(1.0 / c.body(0).inv_inertia == Approx(0.4 * m * 36e-6).epsilon(1e-14));
    CHECK(1.0 / c.body(1).inv_inertia == Approx(0.4 * 1e-3 * 9e-6).epsilon(1e-14));
    CHECK_THROWS_AS(c.add(1, r, 2.0 * m), drumbeat::InternalError);
}

TEST_CASE("particle catalogue: assigned from a re-sorted state", "[unit]") {
    ParticleState p;
    for (int k = 0; k < 5; ++k) {
        const bool big = k % 2 == 0;
        p.add(big ? 0 : 1, big ? 0.006 : 0.003, big ? 7e-3 : 9e-4, Vec3(k, 0, 0), Vec3::Zero(),
              Vec3::Zero());
    }
    const std::vector<std::uint32_t> order = {4, 1, 3, 0, 2};
    p.permute(order, 1);
    ParticleCatalogue c;
    c.assign(p);
    REQUIRE(c.size() == 5);
    for (std::uint32_t id = 0; id < 5; ++id) {
        CHECK(c.species(id) == (id % 2 == 0 ? 0 : 1));
        CHECK(c.body(id).radius == (id % 2 == 0 ? 0.006 : 0.003));
    }
    const double kept = p.radius[2];
    p.radius[2] = 0.009; // one particle of species 0 of another size
    ParticleCatalogue d;
    CHECK_THROWS_AS(d.assign(p), drumbeat::SchemaMismatch);
    p.radius[2] = kept;
    d.assign(p);
    CHECK(d.size() == 5);
    p.id[0] = 9; // not a permutation of 0..N−1
    CHECK_THROWS_AS(d.assign(p), drumbeat::SchemaMismatch);
}
