// The layout of the synthetic city, shared by the route planner and the scene: a Manhattan grid
// of streets along x and y (scene frame: x east, y north, z up, metres) with building blocks in
// between. Cross-section of a street, by distance w from its centre line:
//   |w| < 4     two travel lanes (cars drive on the right, lane centre at |w| = 2)
//   4..6.5      parking lanes
//   6.5..10     sidewalks, then facades
#pragma once

namespace matchloc::synth::city {

constexpr double kBlockPeriod = 80.0;  // street centre lines at multiples of this
constexpr double kStreetHalfWidth = 10.0;
constexpr double kRoadHalfWidth = 6.5;
constexpr double kParkingInner = 4.0;
constexpr double kLaneOffset = 2.0;

// The ray-casting grid: cells of kCell metres, aligned so that street edges fall on cell borders
// (cell k spans [k * kCell - kCellOffset, (k + 1) * kCell - kCellOffset)).
constexpr double kCell = 4.0;
constexpr double kCellOffset = 2.0;
constexpr int kCellsPerPeriod = 20;
constexpr int kStreetCells = 3;  // cells 0..2 and 18..19 of a period are street (|w| <= 10)
constexpr int kLotCells = 3;     // buildings stand on 12 m x 12 m lots, 5 x 5 lots per block
constexpr int kLotsPerBlock = 5;

constexpr double kMaxBuildingHeight = 34.0;

}  // namespace matchloc::synth::city
