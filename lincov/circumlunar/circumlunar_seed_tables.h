#pragma once
// The five Monte Carlo runs per procedure of seed 000 (Levine 1963, sec. 8), as printed:
// Tables 2-5 (velocity corrections at points 1-6, mph) and Tables 6-9 (terminal conditions at
// indicated perigee, in the seed's units and row order, lincov::TerminalKeys()). Procedure
// index 0..3 = procedures 1..4. The extracted text prints each table's numbers before its
// caption; the assignment follows the captions' order (Table 2 first, ...). These are five
// samples each, to compare with our distributions, not sample by sample.
namespace lincov::seed000 {

inline constexpr int kRuns = 5;

/// Tables 2-5: [procedure][point][run], mph.
inline constexpr double kCorrectionsMph[4][6][kRuns] = {
    {{74, 80, 17, 130, 51},
     {13, 9, 2, 3, 6},
     {5, 1, 1, 1, 1},
     {57, 33, 15, 43, 33},
     {48, 69, 37, 81, 10},
     {34, 26, 20, 29, 25}},
    {{74, 80, 17, 130, 51},
     {13, 9, 2, 3, 6},
     {5, 1, 1, 1, 1},
     {74, 46, 23, 62, 31},
     {17, 17, 15, 19, 15},
     {28, 26, 19, 27, 23}},
    {{74, 80, 17, 130, 51},
     {13, 9, 2, 3, 6},
     {5, 1, 1, 1, 1},
     {88, 56, 33, 73, 43},
     {2, 1, 1, 2, 1},
     {3, 1, 1, 1, 1}},
    {{74, 80, 17, 130, 51},
     {13, 9, 2, 3, 6},
     {8, 37, 8, 46, 25},
     {10, 35, 3, 41, 19},
     {1, 1, 1, 1, 1},
     {6, 4, 2, 7, 7}},
};

/// Tables 2-5 "TOTAL" rows, mph.
inline constexpr double kTotalMph[4][kRuns] = {{231, 218, 93, 287, 127},
                                               {210, 178, 78, 242, 127},
                                               {185, 148, 56, 210, 103},
                                               {112, 165, 33, 228, 109}};

/// Tables 6-9: [procedure][quantity][run]: perigee time change h, perigee radius change mi,
/// radial velocity mph, heading error deg, range change mi, inclination change deg, latitude
/// change deg, longitude change deg.
inline constexpr double kTerminal[4][8][kRuns] = {
    {{.35, .11, .13, .15, .24},
     {2.0, 3.7, 1.0, .7, 2.2},
     {64, 54, 31, 22, 37},
     {.07, .08, .05, .06, .07},
     {506, 293, 272, 317, 382},
     {-4.1, -2.3, -2.0, -2.9, -2.5},
     {-.4, .1, .2, -.2, .2},
     {-7.5, -4.8, -4.5, -5.3, -6.3}},
    {{.35, .11, .13, .15, .24},
     {2.0, 3.7, 1.0, .7, 2.2},
     {64, 55, 31, 21, 37},
     {.07, .08, .04, .06, .07},
     {506, 292, 272, 315, 382},
     {-3.8, -1.6, -1.7, -2.1, -2.6},
     {-.2, .5, .3, .3, .2},
     {-8.4, -4.7, -4.4, -5.1, -6.3}},
    {{.35, .11, .14, .15, .24},
     {2.0, 3.7, 1.0, .7, 2.2},
     {64, 52, 31, 20, 37},
     {.02, .03, .006, .01, .02},
     {342, 126, 110, 150, 219},
     {-4.2, -1.8, -1.9, -2.3, -2.9},
     {-1.2, -.4, -.5, -.6, -.8},
     {-6.1, -2.3, -2.1, -2.8, -3.9}},
    {{.02, .21, .03, .24, .12},
     {2.1, 3.8, 1.1, .9, 1.5},
     {59, 63, 30, 27, 22},
     {.02, .03, .007, .01, .02},
     {36, 199, 10, 214, 94},
     {-.3, -2.5, -.3, -2.9, 1.8},
     {0, -.6, -.1, -.7, .5},
     {-.6, -3.6, -.2, -3.9, 1.8}},
};

/// Sec. 7: corrections under perfect injection and measurements, mph: procedure 2's "adjusted
/// time" law (0.006 0.9 0.03 30 16 21), improved perigee (procedure 3) and at 3 aim for 4.
inline constexpr double kPerfectMph[3][6] = {
    {0.006, 0.9, 0.03, 30, 16, 21}, {0.006, 0.9, 0.03, 42, 1, 4}, {0.006, 0.9, 7, 2, 0.3, 4}};

}  // namespace lincov::seed000
