# The functions the compiled flight cimports (touchdown_kernel.py is their source).
cpdef void clearances(const double[::1] x, const double[::1] pose, const double[::1] geometry,
                      double[:, ::1] work, double[::1] out) noexcept
cpdef bint relative_to_pad(const double[::1] x, const double[::1] pose, double[:, ::1] R,
                           double[::1] rel) noexcept
