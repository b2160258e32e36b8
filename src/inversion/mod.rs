//! Thickness of the brittle layer, T = S / f(ω), for catalogued and user faults.
