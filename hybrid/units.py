"""The unit system of `hybrid`, in one place.

Internal units are the case-file units: length µm, time µs, stress MPa, velocity m/s (= µm/µs),
force per unit thickness N/m (= MPa·µm), energy per unit thickness µJ/m (= N/m·µm).
Only two quantities need a conversion on load (kernels never convert):

* density: kg/m^3 -> mass per unit thickness per µm^2.  With F = m a, 1 N/m = m_u * 1 µm/µs^2
  = m_u * 1e6 m/s^2, so the mass unit is m_u = 1e-6 kg/m, and rho [kg/m^3] * 1 µm^2
  = rho * 1e-12 kg/m = rho * 1e-6 m_u.
* acceleration (gravity): m/s^2 -> µm/µs^2 = 1e6 m/s^2.
"""

__all__ = ["UNITS_LINE", "DENSITY", "ACCELERATION", "density_to_internal", "acceleration_to_internal"]

UNITS_LINE = (
    "length um, time us, stress MPa, contact stiffness MPa/um, velocity m/s (= um/us), "
    "force per unit thickness N/m (= MPa um), density kg/m^3, angle rad, angular velocity rad/us, "
    "acceleration m/s^2, energy per unit thickness uJ/m (= N/m um)"
)

#: factor from kg/m^3 to the internal mass unit per µm^2 (mass per unit thickness: 1e-6 kg/m)
DENSITY = 1e-6
#: factor from m/s^2 to µm/µs^2
ACCELERATION = 1e-6


def density_to_internal(rho_kg_m3):
    """Density in kg/m^3 to internal mass per µm^2 (mass unit 1e-6 kg/m per unit thickness)."""
    return rho_kg_m3 * DENSITY


def acceleration_to_internal(a_m_s2):
    """Acceleration in m/s^2 to µm/µs^2."""
    return a_m_s2 * ACCELERATION
