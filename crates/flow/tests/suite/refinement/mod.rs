//! Local refinement: the composite-grid Poisson solver and flows on nested refined boxes.

mod composite_flow;
mod composite_poisson;
