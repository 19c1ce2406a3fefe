# The function the keypoint camera's kernel cimports (cue_mount_kernel.py is its source).
cpdef void cue_frame(const double[::1] platform, double cue_ahead_m, double cue_up_m,
                     bint stabilized, double[:, ::1] R_WQ, double[::1] p_WQ) noexcept
