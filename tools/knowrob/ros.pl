% SPDX-License-Identifier: BSD-3-Clause
%
% ROS package lookup without ROS, for KnowRob code run on somkb
% (tools/knowrob-tests). The packages are '$ros_package'(Name, Dir) facts
% that the tool writes; register_ros_package/1 puts <pkg>/prolog/ first on
% library_directory/1 and consults <pkg>/prolog/init.pl, as rosprolog does.

:- dynamic ros_package_initialized/1.
:- dynamic '$ros_package'/2.

%% rospack_package_path(+Package, -Path): the package's folder.
rospack_package_path(Package, Path) :-
    nonvar(Package),
    '$ros_package'(Package, Path), !.

register_ros_package(Package) :- register_ros_package(Package, _).

register_ros_package(Package, _) :-
    ros_package_initialized(Package), !.
register_ros_package(Package, Dir) :-
    (   rospack_package_path(Package, Path) -> true
    ;   throw(error(existence_error(ros_package, Package), _))
    ),
    atom_concat(Path, '/prolog/', Dir),
    asserta(library_directory(Dir)),
    assertz(file_search_path(ros, Dir)),
    assertz(ros_package_initialized(Package)),
    atom_concat(Dir, 'init.pl', Init),
    catch(consult(Init), error(existence_error(source_sink, _), _), true).

use_ros_module(Package, File) :-
    register_ros_package(Package, Dir),
    atom_concat(Dir, File, Path),
    use_module(Path).
