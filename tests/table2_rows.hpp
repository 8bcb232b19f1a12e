#pragma once
// The rows of Table 2 of Herman (2024), in the paper's order, written out by hand: the tests
// compare the lists the code derives (the smooth indices, reproduce's table) against it.
#include <string>
#include <vector>

namespace auvdx::test {

inline const std::vector<std::string> kTableTwoRows{
    "MIAE_x_e", "MIAE_y_e",    "MIAE_z_e",     "MIAE_theta_e", "MIAE_psi_e", "mean_x_e",
    "mean_y_e", "mean_z_e",    "mean_theta_e", "mean_psi_e",   "std_x_e",    "std_y_e",
    "std_z_e",  "std_theta_e", "std_psi_e",    "MIAC_tau_u",   "MIAC_tau_q", "MIAC_tau_r",
    "RMS_e_L",  "RMS_e_A",     "mean_K"};

}  // namespace auvdx::test
