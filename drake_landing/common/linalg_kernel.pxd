# The C functions the other kernels cimport (linalg_kernel.py is their source).
cdef bint solve(double[:, ::1] A, double[:, ::1] B, int m, int cols) noexcept
cdef int lstsq(double[:, ::1] A, double[::1] b, int m, int k, double[:, ::1] R,
               double[:, ::1] V, double[::1] x) noexcept
cpdef void rotation_rpy(double roll, double pitch, double yaw, double[:, ::1] R) noexcept
cpdef void angular_velocity_rpy(double roll, double pitch, double yaw, double roll_rate,
                                double pitch_rate, double yaw_rate, double[::1] w) noexcept
