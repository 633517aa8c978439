// The figures of Chen et al., "Gaze Training by Modulated Dropout Improves Imitation Learning"
// (IROS 2019) that `gazedrop report` sets its own results beside (docs/report.md).
#pragma once

namespace gd::app::paper {

// Unseen tracks, steering MAE against uniform dropout (dp 0.1), in percent.
inline constexpr double real_vs_uniform_mae = -28.3;
inline constexpr double estimated_vs_uniform_mae = -23.5;
// MC variance on unseen tracks at matched average drop rate (uniform at dp 0.66), deg^2.
inline constexpr double mc_var_real = 2.23, mc_var_estimated = 2.60, mc_var_blob = 3.88, mc_var_uniform = 4.36;
// Table 1: the estimated gaze maps against the centre blob, in percent.
inline constexpr double kl_seen = -75.6, kl_unseen = -61.5, cc_seen = 23.6, cc_unseen = 9.4;
// Table 2, closed loop on unseen tracks, the estimated-gaze network against uniform dropout, in percent.
inline constexpr double distance_without_infraction = 55.2, distance_between_infractions = 58.5,
                        overtake_success = 31.5;

}  // namespace gd::app::paper
