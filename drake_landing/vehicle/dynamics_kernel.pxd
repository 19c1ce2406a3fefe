# The functions the compiled flight cimports (dynamics_kernel.py is their source).
cpdef void derivatives(const double[::1] params, const double[::1] x,
                       const double[::1] command, const double[::1] force,
                       const double[::1] wind, double[::1] thrusts,
                       double[::1] out) noexcept
cpdef int rotor_thrusts(const double[::1] params, const double[::1] x,
                        const double[::1] command, double[::1] out) noexcept
cpdef void body_derivatives(const double[::1] params, const double[::1] x,
                            const double[::1] thrusts, const double[::1] force,
                            const double[::1] wind, double[::1] out) noexcept
