target_sources(
    beamride_core PRIVATE aerodynamics.cpp atmosphere.cpp gravity.cpp integrator.cpp rigid_body.cpp spin_friction.cpp)
