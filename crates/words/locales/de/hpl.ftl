### Was HPL sagt, auf Deutsch (Schweizer Rechtschreibung, ohne ß; «du» für Kinder, «Sie» für
### Lehrpersonen). Dieselben Ids und Variablen wie auf Englisch (die Tests vergleichen sie).

## Überschriften der Rückmeldung an das Kind

headline-well-done = Gut gemacht!
headline-not-yet = Noch nicht

## Eine Fahrt, für das Kind

run-reached = Der Roboter ist { $place } angekommen.
run-reached-best = Niemand schafft es mit weniger Energie!
run-reached-more = Er hat { $amount ->
        [little] ein wenig mehr Energie
        [much] viel mehr Energie
       *[more] mehr Energie
    } gebraucht als der beste Weg.
run-costly-step = Schau dir Schritt { $step } an: Ein anderer Pfeil spart dort Energie.
run-gauge = { $gauge }  ■ der beste Weg · □ die Energie, die du mehr gebraucht hast
run-left-map = Der Roboter ist bei Schritt { $step } von der Karte gefahren.
run-left-map-hint = Prüfe deine Pfeile bis zu diesem und versuche es noch einmal.
run-out-of-energy = Dem Roboter ist bei Schritt { $step } die Energie ausgegangen.
run-out-of-energy-hint = Dunkler Boden macht den Roboter müde: Such einen helleren Weg.
run-wrong-place = Der Roboter ist { $place } stehen geblieben, nicht { $target }.
run-wrong-place-between = Der Roboter ist zwischen zwei Orten stehen geblieben, nicht { $target }.

## Was die Aufgabe verlangt und das Programm nicht tut, für das Kind

unmet-must-use = Verwende mindestens einen Pfeil { $arrows }.
unmet-too-many-arrows = Verwende höchstens { $allowed } { $allowed ->
        [one] Pfeil
       *[other] Pfeile
    }: Du hast { $used } gebraucht.
unmet-over-budget = Der Roboter hat { $amount ->
        [little] ein wenig mehr Energie
        [much] viel mehr Energie
       *[more] mehr Energie
    } gebraucht, als das Budget erlaubt.
unmet-far-from-best = Für diese Aufgabe brauchst du einen Weg, der fast so wenig Energie braucht wie der beste.

# Das letzte Glied einer Liste: «↑, ↺ oder ↻».
list-or = { $rest } oder { $last }

## Die Ansicht der Lehrperson: die Zahlen

teacher-passed = Aufgabe gelöst.
teacher-not-passed = Aufgabe nicht gelöst.
teacher-reached-best = Der Roboter ist { $place } angekommen, mit { $energy } Energie: das Minimum.
teacher-reached-more = Der Roboter ist { $place } angekommen, mit { $energy } Energie; der beste Weg braucht { $best }: { $difference } mehr (+{ $percent } %).
teacher-reached = Der Roboter ist { $place } angekommen, mit { $energy } Energie. Kein Minimum bekannt: Der Planer hat innerhalb seiner Suchgrenze keinen Weg gefunden.
teacher-costly-step = Erster teurer Schritt: { $step } (dort gab es eine günstigere Wahl).
teacher-not-about-energy = Diese Aufgabe handelt nicht von Energie: Das Kind erfährt nichts über den besten Weg.
teacher-left-map = Ein Teil des Roboters hat bei Schritt { $step } die Karte verlassen; die Fahrt wurde dort beendet.
teacher-out-of-energy = Die Energie ist bei Schritt { $step } ausgegangen; der Roboter hat dort angehalten.
teacher-wrong-place = Das Programm endete { $place } statt { $target }.
teacher-wrong-place-between = Das Programm endete zwischen zwei Orten statt { $target }.
teacher-pose = Letzte Position: x { $x } cm, y { $y } cm, Richtung { $heading }°.
teacher-start = Start: { $place }, Richtung { $heading }°.
teacher-unmet-must-use = Regel nicht erfüllt: Es fehlt ein Pfeil { $arrows }.
teacher-unmet-too-many-arrows = Regel nicht erfüllt: { $used } Pfeile, höchstens { $allowed } erlaubt.
teacher-unmet-over-budget = Regel nicht erfüllt: { $energy } Energie, { $difference } über dem Budget von { $budget }.
teacher-unmet-far-from-best = Regel nicht erfüllt: { $energy } Energie liegt { $percent } % über dem besten Wert ({ $best }); höchstens { $allowed } % sind erlaubt.

## Die sechs Pfeile

arrow-up = vorwärts
arrow-down = rückwärts
arrow-forward_right = Bogen nach rechts
arrow-forward_left = Bogen nach links
arrow-rotate_right = nach rechts drehen
arrow-rotate_left = nach links drehen

## Die Orte: der Name, und .at, «bei» diesem Ort in einem Satz

place-line-home = das Haus
    .at = beim Haus
place-line-tree = der Baum
    .at = beim Baum
place-line-well = der Brunnen
    .at = beim Brunnen
place-line-bridge = die Brücke
    .at = bei der Brücke
place-line-mill = die Mühle
    .at = bei der Mühle
place-line-castle = das Schloss
    .at = beim Schloss
place-line-lake = der See
    .at = am See
place-justhink-basel = Basel
    .at = in Basel
place-justhink-zurich = Zürich
    .at = in Zürich
place-justhink-st_gallen = St. Gallen
    .at = in St. Gallen
place-justhink-bern = Bern
    .at = in Bern
place-justhink-luzern = Luzern
    .at = in Luzern
place-justhink-chur = Chur
    .at = in Chur
place-justhink-geneve = Genf
    .at = in Genf
place-justhink-interlaken = Interlaken
    .at = in Interlaken
place-justhink-lugano = Lugano
    .at = in Lugano
place-cell = { $cell }
    .at = auf dem Feld { $cell }
place-any = { $name }
    .at = bei { $name }

## Die Karten

map-line-title = Die Strasse
map-line-description = Sieben Orte in einer Reihe, je einen Schritt voneinander entfernt. Zähle die Schritte, um dorthin zu kommen, wo du hinwillst.
map-grid-title = Das Raster
map-grid-description = Ein Raster von Orten mit dunklen Feldern: Wer um sie herum fährt, spart Energie.
map-justhink-title = Schweizer Städte
map-justhink-description = Lange, günstige Strassen rund um die Karte, kurze graue Abkürzungen durch die Mitte: Welcher Weg kostet am wenigsten?

## Die Aufgaben

task-first-steps-title = Erste Schritte
task-first-steps-text = Der Roboter wohnt im Haus. Lass ihn zum Brunnen fahren.
task-first-steps-teacher = Abfolge: Ein Pfeil ist ein Schritt von 11 cm, der Abstand zwischen zwei Orten. Zwei ↑-Karten. Lassen Sie die Kinder die Orte zählen, bevor sie zeichnen.

task-to-the-lake-title = Bis zum See
task-to-the-lake-text = Lass den Roboter jetzt vom Haus bis zum See fahren.
task-to-the-lake-teacher = Sechs ↑ hintereinander. Ein guter Moment, um ein Blatt (eine lange Reihe) mit Karten zu vergleichen (da ist schnell eine Karte mehr hingelegt).

task-backwards-title = Rückwärts
task-backwards-text = Der Roboter steht beim Schloss und schaut zum See. Bring ihn zur Brücke.
task-backwards-teacher = Zwei Lösungen: ↓ ↓ (rückwärts fahren) oder auf der Stelle wenden (vier ↺ oder vier ↻) und dann ↑ ↑. Fragen Sie, welche kürzer zu schreiben ist und dann, welche weniger Energie braucht.

task-turn-on-the-spot-title = Auf der Stelle drehen
task-turn-on-the-spot-text = Dreh den Roboter auf der Stelle und fahre dann bis zum Feld A3.
task-turn-on-the-spot-teacher = Winkel: Ein ↺ ist ein Achtel einer ganzen Drehung (45°), eine Vierteldrehung sind also zwei. Ein häufiger Fehler ist ein einziges ↺ für einen rechten Winkel: Der Roboter fährt dann schräg davon.

task-quarter-circle-title = Ein Viertelkreis
task-quarter-circle-text = Fahre in einer einzigen Kurve zum Feld B2.
task-quarter-circle-teacher = Der Bogen ↰ endet einen Ort weiter vorn und einen Ort weiter links, nach links gerichtet. Vergleichen Sie mit ↑ ↺ ↺ ↑: derselbe Ort, aber eine andere Richtung und andere Kosten.

task-zigzag-title = Zickzack
task-zigzag-text = Erreiche das Feld C3 mit höchstens { $max_steps } { $max_steps ->
        [one] Pfeil
       *[other] Pfeilen
    }.
task-zigzag-teacher = Zwei Bögen in entgegengesetzte Richtungen (↰ ↱) schaffen es mit zwei Pfeilen. Kinder, die nur ↑ und Drehungen verwenden, brauchen mehr als { $max_steps } Pfeile: ein Grund, die Bögen zu lernen.

task-grid-cheapest-title = Um die dunklen Felder herum
task-grid-cheapest-text = Dunkler Boden macht den Roboter müde. Erreiche das Feld E4 und spare so viel Energie, wie du kannst.
task-grid-cheapest-teacher = Kosten: Die Programme mit den wenigsten Pfeilen fahren über dunkle Felder (etwa 10 000 Einheiten); der Weg um sie herum kostet etwa 8000. Die Lichter des Roboters zeigen die verbleibende Energie; die Prüfung sagt, wie weit das Programm vom besten entfernt ist.

task-bern-title = Von Genf nach Bern
task-bern-text = Fahre von Genf nach Bern.
task-bern-teacher = Die erste Aufgabe auf der Schweizer Karte: Jeder Weg ist recht. Schauen Sie sich die Strassen an: Helle Strassen sind günstig, das Gras ist teuer.

task-luzern-cheap-title = Der sparsame Weg nach Luzern
task-luzern-cheap-text = Fahre von Genf nach Luzern und brauche so wenig Energie, wie du kannst.
task-luzern-cheap-teacher = Wegplanung: Die grauen Abkürzungen durch Luzern sind kürzer, aber dunkler. Vergleichen Sie zwei Programme anhand der Lichter des Roboters, bevor Sie prüfen.

task-st-gallen-budget-title = St. Gallen mit Budget
task-st-gallen-budget-text = Erreiche St. Gallen mit höchstens { $budget } Einheiten Energie.
task-st-gallen-budget-teacher = Ein Budget: Der Weg mit den wenigsten Pfeilen (über die grauen Abkürzungen) kostet etwa 13 200 und scheitert; die lange helle Strasse rund um die Karte kostet etwa 11 500 und besteht.

task-chur-best-title = Der beste Weg nach Chur
task-chur-best-text = Finde einen Weg von Genf nach Chur, der wenig Energie braucht. Findest du sogar den allerbesten?
task-chur-best-teacher = Optimierung wie in JUSThink: Die Prüfung sagt dem Kind in Worten und mit einer Anzeige, wie weit sein Programm vom bestmöglichen entfernt ist; Ihre Ansicht zeigt die Zahlen.

task-zurich-few-arrows-title = Zürich mit wenigen Pfeilen
task-zurich-few-arrows-text = Erreiche Zürich mit höchstens { $max_steps } { $max_steps ->
        [one] Karte
       *[other] Karten
    }.
task-zurich-few-arrows-teacher = Die wenigsten Pfeile heisst nicht die wenigste Energie: Bögen und Abkürzungen sparen Karten, kosten aber Energie. Besprechen Sie, wann was wichtiger ist.

## Das gedruckte Material und das Bild der Fahrt

print-legend-start = Start
print-legend-end = Ende
print-legend-left-map = hier hat der Roboter die Karte verlassen
print-legend-out-of-energy = hier ist die Energie ausgegangen
print-legend-path = Weg
print-legend-step = Schritt
print-energy = Energie
print-start = Start
print-goal = Ziel
print-budget = Budget
print-name = Name
print-cut-along-marks = Entlang der Marken schneiden
print-page = Seite { $row }/{ $column }
print-page-label = { $title }: Seite { $page } von { $total }, Reihe { $row }, Spalte { $column } – mit 100 % drucken, entlang der Marken schneiden
print-assembly-title = Die Karte zusammensetzen
print-assembly-1 = Drucken Sie alle Seiten in Originalgrösse, 100 % (schalten Sie «An Seite anpassen» aus).
print-assembly-2 = Schneiden Sie jede Seite entlang der Marken an ihren Ecken zu.
print-assembly-3 = Legen Sie die Seiten nach ihren Nummern aus: Reihe 1 oben, Spalte 1 links.
print-assembly-4 = Legen Sie die Kanten ohne Lücke und ohne Überlappung aneinander und kleben Sie sie auf der Rückseite zusammen.
print-assembly-5 = Legen Sie die Karte flach hin und kleben Sie ihre Ecken fest.
print-rule-card-title = So zeichnest du dein Programm
print-rule-card-1 = Ein Pfeil auf jede Karte.
print-rule-card-2 = Zeichne den Pfeil gross, mit einer deutlichen Spitze.
print-rule-card-3 = Nimm einen dunklen Stift.
print-rule-card-4 = Lass einen Finger breit Platz zwischen den Karten.
print-rule-card-5 = Lies von links nach rechts und von oben nach unten, wie im Buch.
print-rule-card-6 = Nur diese Pfeile: ↑ ↓ ↱ ↰ ↻ ↺
print-rule-card-7 = Mach das Foto von oben, mit allen Karten darauf.
print-blank-cards-caption = Karten: Zeichne auf jede Karte einen Pfeil und schneide sie dann aus.
print-sheet-template-caption = Programmblatt: Zeichne deine Pfeile in die Kästchen, von links nach rechts, Reihe für Reihe.
print-print-note = mit 100 % drucken (nicht „an Seite anpassen“)
print-gap-label = ein Finger
print-rule-must-use = Benutze: { $arrows }
print-rule-max-steps = Höchstens { $max_steps } Pfeile
print-rule-budget = Energie: höchstens { $budget }
print-rule-best = Brauche so wenig Energie wie möglich.
print-task-number = Aufgabe { $number }
print-start-at = Start: { $place }
print-goal-at = Ziel: { $place }
print-write-on = Zeichne dein Programm auf Karten oder auf ein Programmblatt.
print-task-route = { $map }: { $from } → { $to }
print-teacher-title = Blatt für die Lehrperson
print-key-number = Nr.
print-key-task = Aufgabe und Hinweis
print-key-program = Lösung
print-key-rules = Regeln

## Die Klassen-App (`hpl serve`): die Seite der Gruppe auf einem Handy, dann die Seiten der Lehrperson.
web-join-title = Zu eurer Gruppe
web-join-code = Der Code eurer Gruppe
web-join-button = Beitreten
web-join-unknown = Keine Gruppe hat diesen Code. Schaut den Code noch einmal an oder fragt eure Lehrperson.
web-group-heading = Gruppe { $name }
web-task-heading = Eure Aufgabe
web-task-start = Start: { $place }
web-task-goal = Ziel: { $place }
web-task-energy = Die Energie des Roboters
web-take-photo = Fotografiert eure Pfeile
web-another-photo = Macht noch ein Foto
web-uploading = Das Foto wird gesendet…
web-reading = Eure Pfeile werden gelesen…
web-retrying = Viele Fotos auf einmal. Neuer Versuch…
web-upload-failed = Das Foto ist nicht ganz angekommen. Schickt es noch einmal.
web-too-large = Dieses Foto ist zu gross. Macht es noch einmal.
web-not-photo = Das ist kein Foto. Fotografiert eure Pfeile.
web-no-arrows = Keine Pfeile gefunden. Ist die ganze Zeichnung auf dem Foto?
web-sideways = Das Foto liegt auf der Seite. Haltet das Handy so, dass die Pfeile nach oben zeigen, und macht es noch einmal.
web-busy-table = Das Muster der Tischdecke kann Karten verstecken. Schaut nach, ob jede Karte ihre Nummer hat, oder legt die Karten auf einen einfarbigen Tisch.
web-cards-touch = Einige Karten berühren sich oder liegen übereinander. Dann können Pfeile fehlen. Lasst einen Finger breit Platz zwischen den Karten und macht das Foto noch einmal.
web-card-without-arrow = Auf der Karte mit dem ? wurde kein Pfeil gefunden. Zeichnet den Pfeil dunkler und grösser und macht das Foto noch einmal.
web-card-not-found = Die Karte mit dem ? ist auf dem Tisch schlecht zu sehen, darum fehlt ihr Pfeil. Legt die Karten auf einen dunkleren, einfarbigen Tisch, nicht in den Schatten, und macht das Foto noch einmal.
web-read-heading = Das macht der Roboter
web-arrows-count = { $count ->
    [one] Ein Pfeil
   *[other] { $count } Pfeile
}
web-unsure = Zeichnet diesen Pfeil neu oder tippt darauf, um zu wählen.
web-ignored = Kein Pfeil: wird nicht gezählt.
web-tap-to-change = Tippt auf einen Pfeil, um ihn zu ändern.
web-choose-title = Welcher Pfeil ist es?
web-not-an-arrow = Kein Pfeil
web-cancel = Abbrechen
web-try-map = Probiert es auf der Karte aus
web-run-robot = Lasst den Roboter fahren
web-stop = Stopp
web-running-step = Schritt { $step } von { $steps }
web-stopped = Der Roboter hat angehalten.
web-failed = Mit dem Roboter ist etwas schiefgegangen. Fragt eure Lehrperson.
web-robot-offline = Euer Roboter antwortet nicht. Fragt eure Lehrperson.
web-no-robot = Eure Gruppe hat noch keinen Roboter. Fragt eure Lehrperson.
web-robot-busy = Euer Roboter fährt noch. Drückt auf Stopp oder wartet.
web-next-task = Nächste Aufgabe
web-energy = Energie
web-stars = { $stars ->
    [one] Einer von drei Sternen
   *[other] { $stars } von drei Sternen
}
web-check-first = Prüft zuerst die Pfeile mit einem Fragezeichen.
web-all-tasks-done = Ihr habt alle Aufgaben geschafft!
web-teacher-title = Lehrperson
web-board = Die Klasse
web-stop-all = ALLE STOPPEN
web-stopped-all = { $count ->
    [one] Ein Roboter angehalten.
   *[other] { $count } Roboter angehalten.
}
web-col-group = Gruppe
web-col-code = Code
web-col-task = Aufgabe
web-col-robot = Roboter
web-col-state = Status
web-col-attempts = Fotos
web-col-energy = Energie (bester Weg / Gruppe)
web-col-program = Letztes Programm
web-state-none = noch kein Foto
web-state-read = gelesen
web-state-running = fährt
web-state-done = fertig
web-state-stopped = angehalten
web-state-failed = fehlgeschlagen
web-passed = gelöst
web-robots = Roboter
web-identify = Identifizieren
web-online = antwortet
web-offline = antwortet nicht
web-robot-none = kein Roboter
web-pair = Koppeln
web-assign = Diese Aufgabe zuweisen
web-assign-all = Diese Aufgabe allen Gruppen zuweisen
web-add-group = Gruppe hinzufügen
web-group-name = Name
web-group-colour = Farbe
web-save = Speichern
web-language = Sprache
web-class-language = Sprache der Klasse
web-join-sheet = Anmeldeblatt (ein QR-Code pro Gruppe)
web-join-sheet-title = Scannt den Code eurer Gruppe
web-progress = Fortschritt
web-progress-csv = Fortschritt als CSV herunterladen
web-robot-disagrees = Der Roboter hat nicht getan, was das Programm vorhersagt: Steht er am Start der Aufgabe auf der gedruckten Karte, und ist er kalibriert?
web-attempts-csv = Jedes Foto und jede Fahrt als CSV herunterladen (Fortschritt über die Zeit)
web-progress-chart-intro = Jeder Punkt ist eine Fahrt der Aufgabe: die verbrauchte Energie über den Minuten seit der ersten Fahrt der Klasse. Ein gefüllter Punkt hat die Aufgabe gelöst; die gestrichelte Linie ist die geringste mögliche Energie.
web-chart-minutes = Minuten
web-chart-energy = verbrauchte Energie
web-chart-best = geringste mögliche Energie
web-delete-class = Klasse und ihre Fotos löschen
web-delete-confirm = Alle Fotos und Versuche dieser Klasse löschen? Das lässt sich nicht rückgängig machen.
web-token-needed = Diese Seite braucht den Link für die Lehrperson, den `hpl serve` beim Start angezeigt hat.
web-colour-red = Rot
web-colour-blue = Blau
web-colour-green = Grün
web-colour-orange = Orange
web-colour-purple = Violett
web-colour-yellow = Gelb
web-colour-pink = Rosa
web-colour-brown = Braun
web-print-centre = Drucken
web-print-tasks = Aufgabenkarten und Blatt für die Lehrperson
web-print-cards = leere Pfeilkarten
web-print-sheet = Programmblatt
web-print-rules = Regelkarten
web-print-map-line = die Strassenkarte
web-print-map-grid = die Gitterkarte
web-print-map-justhink = die Schweizer Karte
