# The function the compiled flight cimports (wind_kernel.py is its source).
cpdef void wind_at(double t, const double[::1] wind, const double[::1] gusts,
                   const double[:, ::1] turbulence, double[::1] out) noexcept
