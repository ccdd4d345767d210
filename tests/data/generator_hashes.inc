// Pinned FNV-1a hashes of each generator at 48x24, 5 frames, seed 1 (sequence_generator_test.cpp).
    {"sky-day", 12724315821573358301ull},
    {"tunnel-exit", 8433831419632220134ull},
    {"strobe", 10230953658586423705ull},
    {"night-city", 5217058358830519886ull},
    {"cuts", 1436988705739501486ull},
    {"extremes", 11966932492168128780ull},
    {"orbit", 5688952387468941797ull},
    {"sweep", 8901602811583554004ull},
