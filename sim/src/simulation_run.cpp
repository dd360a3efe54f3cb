// The run loop of Simulation: the drum's spin-up, settling, the output cadence (frames, ledger
// rows, events in the sink's order) and the stop flag. Each step is Simulation::step()
// (simulation_step.cpp).
#include "drumbeat/sim/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace drumbeat::sim {

double Simulation::spun_up_omega() const noexcept {
    const double spin_up = m_scene.drum.spin_up;
    if (!(spin_up > 0.0)) {
        return m_omega_target;
    }
    const double ramp = std::clamp((m_time - m_time_origin) / spin_up, 0.0, 1.0);
    if (ramp >= 1.0) {
        return m_omega_target; // exactly, whatever ω_0
    }
    return m_omega_start + (m_omega_target - m_omega_start) * ramp;
}

void Simulation::set_drum_omega(double omega) {
    m_omega_target = omega;
    m_omega = spun_up_omega();
    update_energy_reference();
}

void Simulation::run(double duration, const std::function<void(const RunProgress&)>& progress) {
    const auto n = static_cast<std::uint64_t>(std::llround(std::max(duration, 0.0) / m_dt));
    const double end_time = m_time + static_cast<double>(n) * m_dt;
    if (m_frames_written == 0) {
        prepare_forces();
        write_output();
    }
    const double interval = m_scene.output.frame_interval;
    for (std::uint64_t s = 0; s < n && !stop_requested(); ++s) {
        step();
        if (m_domain != nullptr && m_steps % DomainHooks::kDrainSteps == 0) {
            m_events.flush(); // every rank's events up to this step reach the writer together
            m_domain->drain_events();
        }
        const double next_frame = m_time_origin + static_cast<double>(m_frames_written) * interval;
        if (interval > 0.0 && m_time >= next_frame - 0.5 * m_dt) {
            write_output();
            if (progress) {
                progress({m_time, end_time, m_steps, m_events.count()});
            }
        }
    }
    m_events.flush();
    gather_state(false); // onto the writer
    if (progress) {
        progress({m_time, end_time, m_steps, m_events.count()});
    }
}

double Simulation::settle(double max_time, double speed_threshold) {
    const double omega = m_omega;
    auto* sink = m_events.sink();
    m_events.set_sink(nullptr);
    m_omega_start = 0.0; // the drum rests while the bed settles, and spins up from rest after
    set_drum_omega(0.0);
    const double start = m_time;
    // every millisecond of settling, clamped so that the cast is defined (and never 0) for any dt
    const auto check_every = static_cast<std::uint64_t>(std::clamp(1e-3 / m_dt, 1.0, 1e12));
    while (m_time - start < max_time && !stop_requested()) {
        step();
        if (m_steps % check_every == 0 && m_time - start > 0.05) {
            const double speed = speed_sum(); // decomposed: the run's, the same on every rank
            if (speed <= speed_threshold * static_cast<double>(std::max<std::size_t>(size(), 1))) {
                break;
            }
        }
    }
    // Decomposed: nothing is gathered. The run's first force sample (prepare_forces) brings the
    // ghosts' state after the second half kick from their owners (after_drift's forward), and
    // nothing else of it reads another rank's particles (its stale test and the energy reference
    // are the owners').
    const double settled = m_time - start;
    // Reset the clock and the account: the run starts at t = 0 from the settled state.
    m_time = m_time_origin = 0;
    m_steps_since_origin = 0;
    m_ledger.restart();
    m_contacts.restart_episodes(0.0);
    m_events = EventCollector(m_options.event_batch_size, m_scene.output.event_ids);
    m_events.set_sink(sink);
    set_drum_omega(omega);
    m_forces_ready = false; // re-sample the forces with the drum speed of the run
    return settled;
}

void Simulation::write_final_output() {
    const double interval = m_scene.output.frame_interval;
    const double last_frame = m_time_origin + static_cast<double>(m_frames_written - 1) * interval;
    auto* sink = m_events.sink();
    if (m_frames_written == 0 || !(interval > 0.0) || m_time <= last_frame + 0.5 * m_dt) {
        return;
    }
    gather_state(false); // the same condition on every rank: all of them call it
    m_events.flush();
    if (sink != nullptr) {
        sink->write_frame(frame());
        sink->write_ledger(ledger());
    }
}

void Simulation::write_output() {
    gather_state(false); // every rank writes (the funnel's collectives) at the same steps
    auto* sink = m_events.sink();
    ++m_frames_written;
    if (sink == nullptr) {
        return;
    }
    m_events.flush();
    sink->write_frame(frame());
    sink->write_ledger(ledger());
}

} // namespace drumbeat::sim
