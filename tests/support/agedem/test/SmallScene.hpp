#pragma once
// A scene text shared by the scene tests (ScenarioTest.cpp, KeptRunsTest.cpp).

namespace agedem::test {

// A small bonded box under a platen: ~200 particles, corrosion on, a few seconds of CPU.
inline const char* kSmallScene = R"(schema_version = 1
name = "small"
seed = 3
[geometry]
shape = "box"
size = [6e-6, 6e-6, 4e-6]
particle_radius = 0.5e-6
radius_spread = 0.2
[bonds]
tensile_strength = 60e6
tensile_strength_sd = 10e6
shear_strength = 600e6
[contacts]
[platen]
force = 1e-4
[corrosion]
beta1 = 1e-10
beta2 = 20.0
activation_stress = 2e6
[clock]
kind = "event"
end_time = 1000.0
eps = 0.1
[output]
first_time = 10.0
count = 5
)";

}  // namespace agedem::test
