// The benchmark families of colav-bench, one registration function per source file.
#pragma once

namespace colav::bench {

void registerCycleBenchmarks();   ///< BM_Cycle/<world>: Planner::step in closed loop
void registerStageBenchmarks();   ///< BM_Stage/<stage>/<world>: each stage alone
void registerCarmenBenchmarks();  ///< BM_CarmenLog/intel: the planner over a real robot's log
void registerAStarBenchmarks();   ///< BM_AStar/{colav,boost}/<grid>: our A* against Boost.Graph's
void registerSimBenchmarks();     ///< BM_Sim/{scan,drive}/<field>: the simulator on BARN fields
void registerBuildBenchmarks();   ///< BM_Build/{world_wall,carmen}/<n>: building from big input
void registerGuiBenchmarks();     ///< BM_Gui/render_frame/<scenario>: one frame of the map view
void registerTrackerBenchmarks();  ///< BM_Tracker/<scene>: one laser tracker update, 720 beams
void registerLinkBenchmarks();    ///< BM_Link/<what>/{crc,hmac}: the robot link's codec

}  // namespace colav::bench
