# bar.dynamic: a 1-D elastic bar with random-field modulus and strength, integrated with CVODE
# through rdea::ode (never SUNDIALS directly). The example model docs/adding-a-model.md walks through.
rdea_add_library(bar SOURCES models/dynamic_bar_model.cpp register_components.cpp DEPS rdea::uq rdea::ode)
