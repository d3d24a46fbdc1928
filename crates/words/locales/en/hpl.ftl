### What HPL says, in English. Every id here exists in fr, de and it with the same variables
### (the crate's tests compare them). Children read the messages without "teacher-" in their id:
### no figures there but step and arrow counts. Numbers for teachers come preformatted.

## Headlines of a child's feedback

headline-well-done = Well done!
headline-not-yet = Not yet

## A run, for the child. $place and $target are "at" phrases ("in Bern", "at the well",
## "on square A3"); $step is a step number, with its arrow when known ("4 (↑)");
## $amount is little, more or much (hpl-words' Amount).

run-reached = The robot arrived { $place }.
run-reached-best = Nobody can do it with less energy!
run-reached-more = It used { $amount ->
        [little] a little more energy
        [much] much more energy
       *[more] more energy
    } than the best way.
run-costly-step = Look at step { $step }: a different arrow there saves energy.
run-gauge = { $gauge }  ■ the best way · □ the extra energy you used
run-left-map = The robot drove off the map at step { $step }.
run-left-map-hint = Check your arrows up to this one and try again.
run-out-of-energy = The robot ran out of energy at step { $step }.
run-out-of-energy-hint = Dark ground tires the robot: look for a lighter way.
run-wrong-place = The robot stopped { $place }, not { $target }.
run-wrong-place-between = The robot stopped between two places, not { $target }.

## What a task asks and the program does not do, for the child. $arrows is a list of arrows
## joined with list-or ("↺ or ↻").

unmet-must-use = Use at least one { $arrows }.
unmet-too-many-arrows = Use at most { $allowed } { $allowed ->
        [one] arrow
       *[other] arrows
    }: you used { $used }.
unmet-over-budget = The robot used { $amount ->
        [little] a little more energy
        [much] much more energy
       *[more] more energy
    } than the budget allows.
unmet-far-from-best = For this task, find a way that needs almost as little energy as the best one.

# The last join of a list: "↑, ↺ or ↻".
list-or = { $rest } or { $last }

## The teacher's view: the figures. $energy, $best, $difference and $budget are energy units,
## $percent a share above the best, $x and $y cm, $heading degrees (counter-clockwise from +x).

teacher-passed = Task passed.
teacher-not-passed = Task not passed.
teacher-reached-best = The robot arrived { $place } using { $energy } energy: the least possible.
teacher-reached-more = The robot arrived { $place } using { $energy } energy; the best way uses { $best }: { $difference } more (+{ $percent } %).
teacher-reached = The robot arrived { $place } using { $energy } energy. No least-energy figure: the planner found no way within its search bound.
teacher-costly-step = First costly step: { $step } (a cheaper choice existed there).
teacher-not-about-energy = This task is not about energy: the child is not told about the best way.
teacher-left-map = Part of the robot left the map during step { $step }; the run stopped there.
teacher-out-of-energy = The energy ran out during step { $step }; the robot stopped there.
teacher-wrong-place = The program ended { $place } instead of { $target }.
teacher-wrong-place-between = The program ended between two places instead of { $target }.
teacher-pose = Last pose: x { $x } cm, y { $y } cm, heading { $heading }°.
teacher-start = Start: { $place }, heading { $heading }°.
teacher-unmet-must-use = Rule not met: the program must use { $arrows }.
teacher-unmet-too-many-arrows = Rule not met: { $used } arrows, at most { $allowed } allowed.
teacher-unmet-over-budget = Rule not met: { $energy } energy, { $difference } over the budget of { $budget }.
teacher-unmet-far-from-best = Rule not met: { $energy } energy is { $percent } % above the best ({ $best }); at most { $allowed } % is allowed.

## The six arrows, by their ids in hpl-core.

arrow-up = forward
arrow-down = backward
arrow-forward_right = curve right
arrow-forward_left = curve left
arrow-rotate_right = turn right
arrow-rotate_left = turn left

## Places: place-<map>-<location>, the name, and .at, the phrase "at" it used inside sentences.

place-line-home = the house
    .at = at the house
place-line-tree = the tree
    .at = at the tree
place-line-well = the well
    .at = at the well
place-line-bridge = the bridge
    .at = at the bridge
place-line-mill = the mill
    .at = at the mill
place-line-castle = the castle
    .at = at the castle
place-line-lake = the lake
    .at = at the lake
place-justhink-basel = Basel
    .at = in Basel
place-justhink-zurich = Zurich
    .at = in Zurich
place-justhink-st_gallen = St. Gallen
    .at = in St. Gallen
place-justhink-bern = Bern
    .at = in Bern
place-justhink-luzern = Lucerne
    .at = in Lucerne
place-justhink-chur = Chur
    .at = in Chur
place-justhink-geneve = Geneva
    .at = in Geneva
place-justhink-interlaken = Interlaken
    .at = in Interlaken
place-justhink-lugano = Lugano
    .at = in Lugano
# A grid cell of any map ("A1").
place-cell = { $cell }
    .at = on square { $cell }
# Any other place, by its tidied id.
place-any = { $name }
    .at = at { $name }

## The shipped maps.

map-line-title = The road
map-line-description = Seven places in a row, one step apart. Count the steps to get where you want.
map-grid-title = The grid
map-grid-description = A grid of places with dark squares: going round them saves energy.
map-justhink-title = Swiss towns
map-justhink-description = Long cheap roads round the map, short grey cuts through the middle: which way costs least?

## The tasks: title and text for the child, the note for the teacher. $max_steps and $budget
## come from tasks.toml.

task-first-steps-title = First steps
task-first-steps-text = The robot lives in the house. Make it drive to the well.
task-first-steps-teacher = Sequencing: one arrow is one step of 11 cm, the distance between two places. Two ↑ cards. Let the children count the places before they draw.

task-to-the-lake-title = All the way to the lake
task-to-the-lake-text = Now drive from the house all the way to the lake.
task-to-the-lake-teacher = Six ↑ in a row. A good moment to compare a sheet (one long row) with cards (easy to add one more).

task-backwards-title = Backwards
task-backwards-text = The robot is at the castle, looking at the lake. Bring it to the bridge.
task-backwards-teacher = Two solutions: ↓ ↓ (drive backwards) or turn round on the spot (four ↺ or four ↻) and then ↑ ↑. Ask which is shorter to write, then which uses less energy.

task-turn-on-the-spot-title = Turn on the spot
task-turn-on-the-spot-text = Turn the robot on the spot, then drive up to square A3.
task-turn-on-the-spot-teacher = Angles: one ↺ is an eighth of a full turn (45°), so a quarter turn is two. A common mistake is one ↺ for a right angle: the robot then drives off diagonally.

task-quarter-circle-title = A quarter circle
task-quarter-circle-text = Drive to square B2 in one smooth curve.
task-quarter-circle-teacher = The arc ↰ ends one place ahead and one place to the left, facing left. Compare with ↑ ↺ ↺ ↑: the same place, but different headings and costs.

task-zigzag-title = Zigzag
task-zigzag-text = Reach square C3 with at most { $max_steps } { $max_steps ->
        [one] arrow
       *[other] arrows
    }.
task-zigzag-teacher = Two arcs in opposite directions (↰ ↱) do it in two. Children who only use ↑ and turns need more than { $max_steps } arrows: a reason to learn the arcs.

task-grid-cheapest-title = Round the dark squares
task-grid-cheapest-text = Dark ground tires the robot. Reach square E4 and keep as much energy as you can.
task-grid-cheapest-teacher = Cost: the programs with the fewest arrows cross dark squares (about 10 000 units); going round them costs about 8000. The robot's lights show the energy left; the check says how far from the best the program is.

task-bern-title = Geneva to Bern
task-bern-text = Drive from Geneva to Bern.
task-bern-teacher = The first task on the Swiss map: any way will do. Look at the roads: light roads are cheap, the grass is expensive.

task-luzern-cheap-title = The cheap way to Lucerne
task-luzern-cheap-text = Drive from Geneva to Lucerne and use as little energy as you can.
task-luzern-cheap-teacher = Path planning: the grey short cuts through Lucerne are shorter but darker. Compare two programs on the robot's lights before checking.

task-st-gallen-budget-title = St. Gallen on a budget
task-st-gallen-budget-text = Reach St. Gallen with at most { $budget } units of energy.
task-st-gallen-budget-teacher = A budget: the route with the fewest arrows (through the grey cuts) costs about 13 200 and fails; the long light road round the map costs about 11 500 and passes.

task-chur-best-title = The best way to Chur
task-chur-best-text = Find a way from Geneva to Chur that uses little energy. Can you find the very best one?
task-chur-best-teacher = Optimisation, as in JUSThink: the check tells the child in words and with a gauge how far the program is from the best possible; your view shows the figures.

task-zurich-few-arrows-title = Zurich in few arrows
task-zurich-few-arrows-text = Reach Zurich with at most { $max_steps } { $max_steps ->
        [one] card
       *[other] cards
    }.
task-zurich-few-arrows-teacher = Fewest arrows is not least energy: arcs and short cuts save cards but cost energy. Discuss which matters when.

## Printed materials and the run picture.

print-legend-start = start
print-legend-end = end
print-legend-left-map = the robot left the map here
print-legend-out-of-energy = the energy ran out here
print-legend-path = path
print-legend-step = step
print-energy = energy
print-start = Start
print-goal = Goal
print-budget = Budget
print-name = Name
print-cut-along-marks = Cut along the marks
print-page = Page { $row }/{ $column }
print-page-label = { $title }: page { $page } of { $total }, row { $row }, column { $column } – print at 100 %, cut along the marks
print-assembly-title = Putting the map together
print-assembly-1 = Print every page at 100 % (turn off “fit to page”).
print-assembly-2 = Cut each page along the marks at its corners.
print-assembly-3 = Lay the pages out by their numbers: row 1 at the top, column 1 on the left.
print-assembly-4 = Put the edges together, with no gap and no overlap, and tape them from the back.
print-assembly-5 = Lay the map flat and tape down its corners.
print-rule-card-title = How to draw your program
print-rule-card-1 = One arrow on each card.
print-rule-card-2 = Draw the arrow big, with a clear head.
print-rule-card-3 = Use a dark pen.
print-rule-card-4 = Leave a finger's gap between the cards.
print-rule-card-5 = Read left to right, then top to bottom, like a book.
print-rule-card-6 = Only these arrows: ↑ ↓ ↱ ↰ ↻ ↺
print-rule-card-7 = Take the photo from above, with all the cards in it.
print-blank-cards-caption = Cards: draw one arrow on each card, then cut them out.
print-sheet-template-caption = Program sheet: draw your arrows in the boxes, left to right, row by row.
print-print-note = print at 100 % (no “fit to page”)
print-gap-label = a finger
print-rule-must-use = Use: { $arrows }
print-rule-max-steps = At most { $max_steps } arrows
print-rule-budget = Energy budget: { $budget }
print-rule-best = Use as little energy as you can.
print-task-number = Task { $number }
print-start-at = Start: { $place }
print-goal-at = Goal: { $place }
print-write-on = Draw your program on cards or on a program sheet.
print-task-route = { $map }: { $from } → { $to }
print-teacher-title = Teacher's sheet
print-key-number = No.
print-key-task = Task and note
print-key-program = Answer
print-key-rules = Rules

## The classroom app (`hpl serve`): the group's page on a phone, then the teacher's pages.
web-join-title = Join your group
web-join-code = Your group's code
web-join-button = Join
web-join-unknown = No group has this code. Look at the code again, or ask your teacher.
web-group-heading = Group { $name }
web-task-heading = Your task
web-task-start = Start: { $place }
web-task-goal = Goal: { $place }
web-task-energy = The robot's energy
web-take-photo = Take a photo of your arrows
web-another-photo = Take another photo
web-uploading = Sending the photo…
web-reading = Reading your arrows…
web-retrying = Many photos at once. Trying again…
web-upload-failed = The photo did not arrive whole. Send it again.
web-too-large = This photo is too big. Take it again.
web-not-photo = This is not a photo. Take a photo of your arrows.
web-no-arrows = No arrows found. Is the whole drawing in the photo?
web-sideways = The photo is on its side. Hold the phone so the arrows point up, and take it again.
web-busy-table = The tablecloth's pattern can hide cards. Check that every card has its number, or put the cards on a plain table.
web-cards-touch = Some cards touch or lie on top of each other, so arrows can go missing. Leave a finger's gap between the cards and take the photo again.
web-card-without-arrow = No arrow was found on the card marked ?. Draw its arrow darker and bigger, then take the photo again.
web-card-not-found = The card marked ? is hard to see on the table, so its arrow is missing. Put the cards on a darker table with no pattern, out of shadows, then take the photo again.
web-read-heading = What the robot will do
web-arrows-count = { $count ->
    [one] One arrow
   *[other] { $count } arrows
}
web-unsure = Redraw this one, or tap to choose.
web-ignored = Not an arrow: left out.
web-tap-to-change = Tap an arrow to change it.
web-choose-title = Which arrow is it?
web-not-an-arrow = Not an arrow
web-cancel = Cancel
web-try-map = Try it on the map
web-run-robot = Run the robot
web-stop = Stop
web-running-step = Step { $step } of { $steps }
web-stopped = The robot stopped.
web-failed = Something went wrong with the robot. Ask your teacher.
web-robot-offline = Your robot does not answer. Ask your teacher.
web-no-robot = Your group has no robot yet. Ask your teacher.
web-robot-busy = Your robot is still driving. Press Stop or wait.
web-next-task = Next task
web-energy = Energy
web-stars = { $stars ->
    [one] One star of three
   *[other] { $stars } stars of three
}
web-check-first = First check the arrows marked with a question mark.
web-all-tasks-done = You have done every task!
web-teacher-title = Teacher
web-board = The class
web-stop-all = STOP ALL
web-stopped-all = { $count ->
    [one] One robot stopped.
   *[other] { $count } robots stopped.
}
web-col-group = Group
web-col-code = Code
web-col-task = Task
web-col-robot = Robot
web-col-state = State
web-col-attempts = Photos
web-col-energy = Energy (best / theirs)
web-col-program = Last program
web-state-none = no photo yet
web-state-read = read
web-state-running = running
web-state-done = done
web-state-stopped = stopped
web-state-failed = failed
web-passed = passed
web-robots = Robots
web-identify = Identify
web-online = answers
web-offline = does not answer
web-robot-none = no robot
web-pair = Pair
web-assign = Give this task
web-assign-all = Give this task to every group
web-add-group = Add a group
web-group-name = Name
web-group-colour = Colour
web-save = Save
web-language = Language
web-class-language = Language of the class
web-join-sheet = Join sheet (one QR code per group)
web-join-sheet-title = Scan the code of your group
web-progress = Progress
web-progress-csv = Download the progress as CSV
web-robot-disagrees = The robot did not do what the program predicts: does it stand on the task's start, on the printed map, and is it calibrated?
web-attempts-csv = Download every photo and run as CSV (progress over time)
web-progress-chart-intro = Each dot is a run of the task: the energy it used, against the minutes since the class's first run of it. A filled dot passed the task; the dashed line is the least energy possible.
web-chart-minutes = minutes
web-chart-energy = energy used
web-chart-best = least energy possible
web-delete-class = Delete the class and its photos
web-delete-confirm = Delete every photo and attempt of this class? This cannot be undone.
web-token-needed = This page needs the teacher's link that `hpl serve` printed when it started.
web-colour-red = Red
web-colour-blue = Blue
web-colour-green = Green
web-colour-orange = Orange
web-colour-purple = Purple
web-colour-yellow = Yellow
web-colour-pink = Pink
web-colour-brown = Brown
web-print-centre = Print
web-print-tasks = task cards and the teacher's sheet
web-print-cards = blank arrow cards
web-print-sheet = program sheet
web-print-rules = rule cards
web-print-map-line = the road map
web-print-map-grid = the grid map
web-print-map-justhink = the Swiss map
