### Ce que dit HPL, en français (tutoiement pour les enfants, vouvoiement pour les enseignants).
### Les mêmes ids et variables qu'en anglais (les tests du crate les comparent). Une espace
### insécable (U+00A0) précède : ! ? ; % et sépare les milliers.

## Titres du retour à l'enfant

headline-well-done = Bravo !
headline-not-yet = Pas encore

## Un parcours, pour l'enfant

run-reached = Le robot est arrivé { $place }.
run-reached-best = Personne ne peut le faire avec moins d'énergie !
run-reached-more = Il a utilisé { $amount ->
        [little] un peu plus d'énergie
        [much] beaucoup plus d'énergie
       *[more] plus d'énergie
    } que le meilleur chemin.
run-costly-step = Regarde l'étape { $step } : une autre flèche à cet endroit économise de l'énergie.
run-gauge = { $gauge }  ■ le meilleur chemin · □ l'énergie que tu as utilisée en plus
run-left-map = Le robot est sorti de la carte à l'étape { $step }.
run-left-map-hint = Vérifie tes flèches jusqu'à celle-ci et essaie encore.
run-out-of-energy = Le robot est tombé en panne d'énergie à l'étape { $step }.
run-out-of-energy-hint = Le sol sombre fatigue le robot : cherche un chemin plus clair.
run-wrong-place = Le robot s'est arrêté { $place }, pas { $target }.
run-wrong-place-between = Le robot s'est arrêté entre deux lieux, pas { $target }.

## Ce que la tâche demande et que le programme ne fait pas, pour l'enfant

unmet-must-use = Utilise au moins une flèche { $arrows }.
unmet-too-many-arrows = Utilise au plus { $allowed } { $allowed ->
        [one] flèche
       *[other] flèches
    } : tu en as utilisé { $used }.
unmet-over-budget = Le robot a utilisé { $amount ->
        [little] un peu plus d'énergie
        [much] beaucoup plus d'énergie
       *[more] plus d'énergie
    } que le budget ne le permet.
unmet-far-from-best = Pour cette tâche, trouve un chemin qui demande presque aussi peu d'énergie que le meilleur.

# La dernière liaison d'une liste : « ↑, ↺ ou ↻ ».
list-or = { $rest } ou { $last }

## La vue de l'enseignant : les chiffres

teacher-passed = Tâche réussie.
teacher-not-passed = Tâche non réussie.
teacher-reached-best = Le robot est arrivé { $place } avec { $energy } unités d'énergie : le minimum possible.
teacher-reached-more = Le robot est arrivé { $place } avec { $energy } unités d'énergie ; le meilleur chemin en demande { $best } : { $difference } de plus (+{ $percent } %).
teacher-reached = Le robot est arrivé { $place } avec { $energy } unités d'énergie. Pas de minimum connu : le planificateur n'a trouvé aucun chemin dans les limites de sa recherche.
teacher-costly-step = Première étape coûteuse : { $step } (un choix moins cher existait à cet endroit).
teacher-not-about-energy = Cette tâche ne porte pas sur l'énergie : l'enfant n'est pas informé du meilleur chemin.
teacher-left-map = Une partie du robot est sortie de la carte pendant l'étape { $step } ; le parcours s'est arrêté là.
teacher-out-of-energy = L'énergie s'est épuisée pendant l'étape { $step } ; le robot s'est arrêté là.
teacher-wrong-place = Le programme s'est terminé { $place } au lieu de { $target }.
teacher-wrong-place-between = Le programme s'est terminé entre deux lieux au lieu de { $target }.
teacher-pose = Dernière position : x { $x } cm, y { $y } cm, orientation { $heading }°.
teacher-start = Départ : { $place }, orientation { $heading }°.
teacher-unmet-must-use = Règle non respectée : le programme doit utiliser { $arrows }.
teacher-unmet-too-many-arrows = Règle non respectée : { $used } flèches, { $allowed } au plus.
teacher-unmet-over-budget = Règle non respectée : { $energy } unités d'énergie, { $difference } de plus que le budget de { $budget }.
teacher-unmet-far-from-best = Règle non respectée : { $energy } unités d'énergie, soit { $percent } % au-dessus du meilleur ({ $best }) ; { $allowed } % au plus sont admis.

## Les six flèches

arrow-up = avancer
arrow-down = reculer
arrow-forward_right = virage à droite
arrow-forward_left = virage à gauche
arrow-rotate_right = tourner à droite
arrow-rotate_left = tourner à gauche

## Les lieux : le nom, et .at, « à » ce lieu dans une phrase

place-line-home = la maison
    .at = à la maison
place-line-tree = l'arbre
    .at = à l'arbre
place-line-well = le puits
    .at = au puits
place-line-bridge = le pont
    .at = au pont
place-line-mill = le moulin
    .at = au moulin
place-line-castle = le château
    .at = au château
place-line-lake = le lac
    .at = au lac
place-justhink-basel = Bâle
    .at = à Bâle
place-justhink-zurich = Zurich
    .at = à Zurich
place-justhink-st_gallen = Saint-Gall
    .at = à Saint-Gall
place-justhink-bern = Berne
    .at = à Berne
place-justhink-luzern = Lucerne
    .at = à Lucerne
place-justhink-chur = Coire
    .at = à Coire
place-justhink-geneve = Genève
    .at = à Genève
place-justhink-interlaken = Interlaken
    .at = à Interlaken
place-justhink-lugano = Lugano
    .at = à Lugano
place-cell = { $cell }
    .at = sur la case { $cell }
place-any = { $name }
    .at = à { $name }

## Les cartes

map-line-title = La route
map-line-description = Sept lieux en ligne, à un pas l'un de l'autre. Compte les pas pour arriver où tu veux.
map-grid-title = La grille
map-grid-description = Une grille de lieux avec des cases sombres : les contourner économise de l'énergie.
map-justhink-title = Villes suisses
map-justhink-description = De longues routes bon marché autour de la carte, de courts raccourcis gris au milieu : quel chemin coûte le moins ?

## Les tâches

task-first-steps-title = Premiers pas
task-first-steps-text = Le robot habite dans la maison. Fais-le rouler jusqu'au puits.
task-first-steps-teacher = Séquence : une flèche est un pas de 11 cm, la distance entre deux lieux. Deux cartes ↑. Laissez les enfants compter les lieux avant de dessiner.

task-to-the-lake-title = Jusqu'au lac
task-to-the-lake-text = Maintenant, fais rouler le robot de la maison jusqu'au lac.
task-to-the-lake-teacher = Six ↑ à la suite. Un bon moment pour comparer une feuille (une longue rangée) et des cartes (il est facile d'en ajouter une).

task-backwards-title = En marche arrière
task-backwards-text = Le robot est au château et regarde vers le lac. Amène-le au pont.
task-backwards-teacher = Deux solutions : ↓ ↓ (marche arrière) ou faire demi-tour sur place (quatre ↺ ou quatre ↻), puis ↑ ↑. Demandez laquelle est la plus courte à écrire, puis laquelle consomme le moins d'énergie.

task-turn-on-the-spot-title = Tourner sur place
task-turn-on-the-spot-text = Fais tourner le robot sur place, puis fais-le avancer jusqu'à la case A3.
task-turn-on-the-spot-teacher = Angles : un ↺ est un huitième de tour (45°), un quart de tour en demande donc deux. Erreur fréquente : un seul ↺ pour un angle droit ; le robot part alors en diagonale.

task-quarter-circle-title = Un quart de cercle
task-quarter-circle-text = Va jusqu'à la case B2 en un seul virage.
task-quarter-circle-teacher = L'arc ↰ se termine un lieu plus loin et un lieu à gauche, tourné vers la gauche. Comparez avec ↑ ↺ ↺ ↑ : le même lieu, mais une autre orientation et un autre coût.

task-zigzag-title = Zigzag
task-zigzag-text = Atteins la case C3 avec au plus { $max_steps } { $max_steps ->
        [one] flèche
       *[other] flèches
    }.
task-zigzag-teacher = Deux arcs dans des sens opposés (↰ ↱) y arrivent en deux flèches. Les enfants qui n'utilisent que ↑ et les rotations ont besoin de plus de { $max_steps } flèches : une raison d'apprendre les arcs.

task-grid-cheapest-title = Autour des cases sombres
task-grid-cheapest-text = Le sol sombre fatigue le robot. Atteins la case E4 en gardant le plus d'énergie possible.
task-grid-cheapest-teacher = Coût : les programmes qui ont le moins de flèches traversent des cases sombres (environ 10 000 unités) ; les contourner coûte environ 8000. Les lumières du robot montrent l'énergie qui reste ; la vérification indique à quelle distance du meilleur se trouve le programme.

task-bern-title = De Genève à Berne
task-bern-text = Va de Genève à Berne.
task-bern-teacher = Première tâche sur la carte de la Suisse : n'importe quel chemin convient. Regardez les routes : les routes claires coûtent peu, l'herbe coûte cher.

task-luzern-cheap-title = Le chemin économe jusqu'à Lucerne
task-luzern-cheap-text = Va de Genève à Lucerne en utilisant le moins d'énergie possible.
task-luzern-cheap-teacher = Planification de chemin : les raccourcis gris qui passent par Lucerne sont plus courts mais plus sombres. Comparez deux programmes sur les lumières du robot avant de vérifier.

task-st-gallen-budget-title = Saint-Gall avec un budget
task-st-gallen-budget-text = Atteins Saint-Gall avec au plus { $budget } unités d'énergie.
task-st-gallen-budget-teacher = Un budget : le chemin qui a le moins de flèches (par les raccourcis gris) coûte environ 13 200 et échoue ; la longue route claire qui fait le tour de la carte coûte environ 11 500 et réussit.

task-chur-best-title = Le meilleur chemin jusqu'à Coire
task-chur-best-text = Trouve un chemin de Genève à Coire qui utilise peu d'énergie. Arriveras-tu à trouver le meilleur de tous ?
task-chur-best-teacher = Optimisation, comme dans JUSThink : la vérification dit à l'enfant, en mots et avec une jauge, à quelle distance du meilleur possible se trouve son programme ; votre vue donne les chiffres.

task-zurich-few-arrows-title = Zurich en peu de flèches
task-zurich-few-arrows-text = Atteins Zurich avec au plus { $max_steps } { $max_steps ->
        [one] carte
       *[other] cartes
    }.
task-zurich-few-arrows-teacher = Le moins de flèches n'est pas le moins d'énergie : les arcs et les raccourcis économisent des cartes mais coûtent de l'énergie. Discutez de ce qui compte, et quand.

## Le matériel imprimé et l'image du parcours

print-legend-start = départ
print-legend-end = arrivée
print-legend-left-map = ici, le robot est sorti de la carte
print-legend-out-of-energy = ici, l'énergie s'est épuisée
print-legend-path = chemin
print-legend-step = étape
print-energy = énergie
print-start = Départ
print-goal = But
print-budget = Budget
print-name = Nom
print-cut-along-marks = Découper le long des repères
print-page = Page { $row }/{ $column }
print-page-label = { $title } : page { $page } sur { $total }, rangée { $row }, colonne { $column } – imprimer à 100 %, découper le long des repères
print-assembly-title = Assembler la carte
print-assembly-1 = Imprimez toutes les pages à 100 % (désactivez « ajuster à la page »).
print-assembly-2 = Découpez chaque page le long des repères, à ses coins.
print-assembly-3 = Disposez les pages selon leurs numéros : la rangée 1 en haut, la colonne 1 à gauche.
print-assembly-4 = Joignez les bords sans espace ni chevauchement et collez-les avec du ruban adhésif au dos.
print-assembly-5 = Posez la carte bien à plat et fixez ses coins avec du ruban adhésif.
print-rule-card-title = Comment dessiner ton programme
print-rule-card-1 = Une seule flèche par carte.
print-rule-card-2 = Dessine la flèche en grand, avec une pointe bien nette.
print-rule-card-3 = Utilise un stylo foncé.
print-rule-card-4 = Laisse un doigt d'espace entre les cartes.
print-rule-card-5 = Lis de gauche à droite, puis de haut en bas, comme dans un livre.
print-rule-card-6 = Seulement ces flèches : ↑ ↓ ↱ ↰ ↻ ↺
print-rule-card-7 = Prends la photo d'en haut, avec toutes les cartes dessus.
print-blank-cards-caption = Cartes : dessine une flèche sur chaque carte, puis découpe-les.
print-sheet-template-caption = Feuille de programme : dessine tes flèches dans les cases, de gauche à droite, rangée par rangée.
print-print-note = imprimer à 100 % (sans « ajuster à la page »)
print-gap-label = un doigt
print-rule-must-use = Utilise : { $arrows }
print-rule-max-steps = Au plus { $max_steps } flèches
print-rule-budget = Énergie disponible : { $budget }
print-rule-best = Utilise le moins d'énergie possible.
print-task-number = Tâche { $number }
print-start-at = Départ : { $place }
print-goal-at = Arrivée : { $place }
print-write-on = Dessine ton programme sur des cartes ou sur une feuille de programme.
print-task-route = { $map } : { $from } → { $to }
print-teacher-title = Feuille de l'enseignant
print-key-number = N°
print-key-task = Tâche et remarque
print-key-program = Solution
print-key-rules = Règles

## L'application de classe (`hpl serve`) : la page du groupe sur un téléphone, puis les pages de l'enseignant.
web-join-title = Rejoignez votre groupe
web-join-code = Le code de votre groupe
web-join-button = Rejoindre
web-join-unknown = Aucun groupe n'a ce code. Regardez encore le code, ou demandez à votre enseignant.
web-group-heading = Groupe { $name }
web-task-heading = Votre tâche
web-task-start = Départ : { $place }
web-task-goal = Arrivée : { $place }
web-task-energy = L'énergie du robot
web-take-photo = Prenez vos flèches en photo
web-another-photo = Prenez une autre photo
web-uploading = Envoi de la photo…
web-reading = Lecture de vos flèches…
web-retrying = Beaucoup de photos en même temps. Nouvel essai…
web-upload-failed = La photo n'est pas arrivée en entier. Envoyez-la encore une fois.
web-too-large = Cette photo est trop grande. Reprenez-la.
web-not-photo = Ce n'est pas une photo. Prenez vos flèches en photo.
web-no-arrows = Aucune flèche trouvée. Tout le dessin est-il bien sur la photo ?
web-sideways = La photo est couchée. Tenez le téléphone pour que les flèches pointent vers le haut, et reprenez-la.
web-busy-table = Les motifs de la nappe peuvent cacher des cartes. Vérifiez que chaque carte a son numéro, ou posez les cartes sur une table unie.
web-cards-touch = Des cartes se touchent ou se chevauchent : des flèches peuvent manquer. Laissez un doigt d'espace entre les cartes et reprenez la photo.
web-card-without-arrow = Aucune flèche n'a été trouvée sur la carte marquée d'un ?. Dessinez sa flèche plus foncée et plus grande, puis reprenez la photo.
web-card-not-found = La carte marquée d'un ? se voit mal sur la table : sa flèche manque. Posez les cartes sur une table plus foncée et unie, hors de l'ombre, puis reprenez la photo.
web-read-heading = Ce que le robot va faire
web-arrows-count = { $count ->
    [one] { $count } flèche
   *[other] { $count } flèches
}
web-unsure = Redessinez cette flèche, ou touchez-la pour choisir.
web-ignored = Pas une flèche : on ne la compte pas.
web-tap-to-change = Touchez une flèche pour la changer.
web-choose-title = Quelle flèche est-ce ?
web-not-an-arrow = Pas une flèche
web-cancel = Annuler
web-try-map = Essayez sur la carte
web-run-robot = Faites rouler le robot
web-stop = Stop
web-running-step = Étape { $step } sur { $steps }
web-stopped = Le robot s'est arrêté.
web-failed = Quelque chose n'a pas marché avec le robot. Demandez à votre enseignant.
web-robot-offline = Votre robot ne répond pas. Demandez à votre enseignant.
web-no-robot = Votre groupe n'a pas encore de robot. Demandez à votre enseignant.
web-robot-busy = Votre robot roule encore. Appuyez sur Stop ou attendez.
web-next-task = Tâche suivante
web-energy = Énergie
web-stars = { $stars ->
    [one] { $stars } étoile sur trois
   *[other] { $stars } étoiles sur trois
}
web-check-first = Vérifiez d'abord les flèches marquées d'un point d'interrogation.
web-all-tasks-done = Vous avez fait toutes les tâches !
web-teacher-title = Enseignant
web-board = La classe
web-stop-all = TOUT ARRÊTER
web-stopped-all = { $count ->
    [one] { $count } robot arrêté.
   *[other] { $count } robots arrêtés.
}
web-col-group = Groupe
web-col-code = Code
web-col-task = Tâche
web-col-robot = Robot
web-col-state = État
web-col-attempts = Photos
web-col-energy = Énergie (meilleur chemin / groupe)
web-col-program = Dernier programme
web-state-none = pas encore de photo
web-state-read = lu
web-state-running = en cours
web-state-done = terminé
web-state-stopped = arrêté
web-state-failed = échec
web-passed = réussi
web-robots = Robots
web-identify = Identifier
web-online = répond
web-offline = ne répond pas
web-robot-none = aucun robot
web-pair = Associer
web-assign = Attribuer cette tâche
web-assign-all = Attribuer cette tâche à tous les groupes
web-add-group = Ajouter un groupe
web-group-name = Nom
web-group-colour = Couleur
web-save = Enregistrer
web-language = Langue
web-class-language = Langue de la classe
web-join-sheet = Feuille de connexion (un code QR par groupe)
web-join-sheet-title = Scannez le code de votre groupe
web-progress = Progression
web-progress-csv = Télécharger la progression en CSV
web-robot-disagrees = Le robot n'a pas fait ce que le programme prévoit : est-il au départ de la tâche, sur la carte imprimée, et est-il étalonné ?
web-attempts-csv = Télécharger chaque photo et chaque essai en CSV (progression dans le temps)
web-progress-chart-intro = Chaque point est un essai de la tâche : l'énergie utilisée, selon les minutes depuis le premier essai de la classe. Un point plein a réussi la tâche ; la ligne pointillée est l'énergie la plus faible possible.
web-chart-minutes = minutes
web-chart-energy = énergie utilisée
web-chart-best = énergie la plus faible possible
web-delete-class = Supprimer la classe et ses photos
web-delete-confirm = Supprimer toutes les photos et tous les essais de cette classe ? Cette action est irréversible.
web-token-needed = Cette page demande le lien de l'enseignant que `hpl serve` a affiché au démarrage.
web-colour-red = Rouge
web-colour-blue = Bleu
web-colour-green = Vert
web-colour-orange = Orange
web-colour-purple = Violet
web-colour-yellow = Jaune
web-colour-pink = Rose
web-colour-brown = Brun
web-print-centre = Imprimer
web-print-tasks = cartes des tâches et feuille de l'enseignant
web-print-cards = cartes de flèches vierges
web-print-sheet = feuille de programme
web-print-rules = cartes des règles
web-print-map-line = la carte de la route
web-print-map-grid = la carte quadrillée
web-print-map-justhink = la carte de la Suisse
