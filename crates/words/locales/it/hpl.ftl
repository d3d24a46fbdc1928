### Che cosa dice HPL, in italiano («tu» ai bambini, forma impersonale per gli insegnanti).
### Gli stessi id e le stesse variabili dell'inglese (i test del crate li confrontano).

## Titoli del riscontro al bambino

headline-well-done = Bravo!
headline-not-yet = Non ancora

## Un percorso, per il bambino

run-reached = Il robot è arrivato { $place }.
run-reached-best = Nessuno ci riesce con meno energia!
run-reached-more = Ha usato { $amount ->
        [little] un po' più di energia
        [much] molta più energia
       *[more] più energia
    } rispetto alla strada migliore.
run-costly-step = Guarda il passo { $step }: lì un'altra freccia fa risparmiare energia.
run-gauge = { $gauge }  ■ la strada migliore · □ l'energia che hai usato in più
run-left-map = Il robot è uscito dalla carta al passo { $step }.
run-left-map-hint = Controlla le tue frecce fino a questa e riprova.
run-out-of-energy = Il robot ha finito l'energia al passo { $step }.
run-out-of-energy-hint = Il terreno scuro stanca il robot: cerca una strada più chiara.
run-wrong-place = Il robot si è fermato { $place }, non { $target }.
run-wrong-place-between = Il robot si è fermato tra due luoghi, non { $target }.

## Quello che il compito chiede e il programma non fa, per il bambino

unmet-must-use = Usa almeno una freccia { $arrows }.
unmet-too-many-arrows = Usa al massimo { $allowed } { $allowed ->
        [one] freccia
       *[other] frecce
    }: ne hai usate { $used }.
unmet-over-budget = Il robot ha usato { $amount ->
        [little] un po' più di energia
        [much] molta più energia
       *[more] più energia
    } di quanta ne permetta il budget.
unmet-far-from-best = Per questo compito trova una strada che richieda quasi la stessa energia di quella migliore.

# L'ultimo legame di un elenco: «↑, ↺ o ↻».
list-or = { $rest } o { $last }

## La vista dell'insegnante: le cifre

teacher-passed = Compito superato.
teacher-not-passed = Compito non superato.
teacher-reached-best = Il robot è arrivato { $place } con { $energy } unità di energia: il minimo possibile.
teacher-reached-more = Il robot è arrivato { $place } con { $energy } unità di energia; la strada migliore ne richiede { $best }: { $difference } in più (+{ $percent } %).
teacher-reached = Il robot è arrivato { $place } con { $energy } unità di energia. Nessun minimo noto: il pianificatore non ha trovato alcuna strada entro il limite della ricerca.
teacher-costly-step = Primo passo costoso: { $step } (lì esisteva una scelta più economica).
teacher-not-about-energy = Questo compito non riguarda l'energia: al bambino non viene detto nulla della strada migliore.
teacher-left-map = Una parte del robot è uscita dalla carta durante il passo { $step }; il percorso si è fermato lì.
teacher-out-of-energy = L'energia è finita durante il passo { $step }; il robot si è fermato lì.
teacher-wrong-place = Il programma è terminato { $place } invece che { $target }.
teacher-wrong-place-between = Il programma è terminato tra due luoghi invece che { $target }.
teacher-pose = Ultima posizione: x { $x } cm, y { $y } cm, direzione { $heading }°.
teacher-start = Partenza: { $place }, direzione { $heading }°.
teacher-unmet-must-use = Regola non rispettata: il programma deve usare { $arrows }.
teacher-unmet-too-many-arrows = Regola non rispettata: { $used } frecce, al massimo { $allowed } ammesse.
teacher-unmet-over-budget = Regola non rispettata: { $energy } unità di energia, { $difference } oltre il budget di { $budget }.
teacher-unmet-far-from-best = Regola non rispettata: { $energy } unità di energia, il { $percent } % sopra il migliore ({ $best }); al massimo il { $allowed } % è ammesso.

## Le sei frecce

arrow-up = avanti
arrow-down = indietro
arrow-forward_right = curva a destra
arrow-forward_left = curva a sinistra
arrow-rotate_right = gira a destra
arrow-rotate_left = gira a sinistra

## I luoghi: il nome, e .at, «a» quel luogo in una frase

place-line-home = la casa
    .at = alla casa
place-line-tree = l'albero
    .at = all'albero
place-line-well = il pozzo
    .at = al pozzo
place-line-bridge = il ponte
    .at = al ponte
place-line-mill = il mulino
    .at = al mulino
place-line-castle = il castello
    .at = al castello
place-line-lake = il lago
    .at = al lago
place-justhink-basel = Basilea
    .at = a Basilea
place-justhink-zurich = Zurigo
    .at = a Zurigo
place-justhink-st_gallen = San Gallo
    .at = a San Gallo
place-justhink-bern = Berna
    .at = a Berna
place-justhink-luzern = Lucerna
    .at = a Lucerna
place-justhink-chur = Coira
    .at = a Coira
place-justhink-geneve = Ginevra
    .at = a Ginevra
place-justhink-interlaken = Interlaken
    .at = a Interlaken
place-justhink-lugano = Lugano
    .at = a Lugano
place-cell = { $cell }
    .at = sulla casella { $cell }
place-any = { $name }
    .at = a { $name }

## Le carte

map-line-title = La strada
map-line-description = Sette luoghi in fila, a un passo l'uno dall'altro. Conta i passi per arrivare dove vuoi.
map-grid-title = La griglia
map-grid-description = Una griglia di luoghi con caselle scure: girarci intorno fa risparmiare energia.
map-justhink-title = Città svizzere
map-justhink-description = Lunghe strade economiche intorno alla carta, brevi scorciatoie grigie nel mezzo: quale strada costa meno?

## I compiti

task-first-steps-title = Primi passi
task-first-steps-text = Il robot abita nella casa. Fallo andare fino al pozzo.
task-first-steps-teacher = Sequenza: una freccia è un passo di 11 cm, la distanza tra due luoghi. Due carte ↑. Far contare i luoghi ai bambini prima che disegnino.

task-to-the-lake-title = Fino al lago
task-to-the-lake-text = Ora fai andare il robot dalla casa fino al lago.
task-to-the-lake-teacher = Sei ↑ di fila. Un buon momento per confrontare un foglio (una lunga riga) con le carte (è facile aggiungerne una).

task-backwards-title = All'indietro
task-backwards-text = Il robot è al castello e guarda verso il lago. Portalo al ponte.
task-backwards-teacher = Due soluzioni: ↓ ↓ (andare all'indietro) oppure girarsi sul posto (quattro ↺ o quattro ↻) e poi ↑ ↑. Chiedere quale è più corta da scrivere, poi quale usa meno energia.

task-turn-on-the-spot-title = Girare sul posto
task-turn-on-the-spot-text = Fai girare il robot sul posto, poi fallo andare fino alla casella A3.
task-turn-on-the-spot-teacher = Angoli: un ↺ è un ottavo di giro (45°), quindi per un quarto di giro ne servono due. Un errore frequente è un solo ↺ per un angolo retto: il robot parte allora in diagonale.

task-quarter-circle-title = Un quarto di cerchio
task-quarter-circle-text = Vai fino alla casella B2 con una sola curva.
task-quarter-circle-teacher = L'arco ↰ finisce un luogo più avanti e un luogo a sinistra, rivolto a sinistra. Confrontare con ↑ ↺ ↺ ↑: lo stesso luogo, ma un'altra direzione e un altro costo.

task-zigzag-title = Zigzag
task-zigzag-text = Raggiungi la casella C3 con al massimo { $max_steps } { $max_steps ->
        [one] freccia
       *[other] frecce
    }.
task-zigzag-teacher = Due archi in direzioni opposte (↰ ↱) bastano. I bambini che usano solo ↑ e le rotazioni hanno bisogno di più di { $max_steps } frecce: un motivo per imparare gli archi.

task-grid-cheapest-title = Attorno alle caselle scure
task-grid-cheapest-text = Il terreno scuro stanca il robot. Raggiungi la casella E4 e conserva più energia possibile.
task-grid-cheapest-teacher = Costo: i programmi con meno frecce attraversano caselle scure (circa 10 000 unità); girarci intorno costa circa 8000. Le luci del robot mostrano l'energia rimasta; la verifica dice quanto il programma è lontano dal migliore.

task-bern-title = Da Ginevra a Berna
task-bern-text = Vai da Ginevra a Berna.
task-bern-teacher = Il primo compito sulla carta svizzera: va bene qualsiasi strada. Osservare le strade: quelle chiare costano poco, l'erba costa cara.

task-luzern-cheap-title = La strada economica per Lucerna
task-luzern-cheap-text = Vai da Ginevra a Lucerna usando meno energia possibile.
task-luzern-cheap-teacher = Pianificazione del percorso: le scorciatoie grigie che passano da Lucerna sono più corte ma più scure. Confrontare due programmi sulle luci del robot prima della verifica.

task-st-gallen-budget-title = San Gallo con un budget
task-st-gallen-budget-text = Raggiungi San Gallo con al massimo { $budget } unità di energia.
task-st-gallen-budget-teacher = Un budget: il percorso con meno frecce (per le scorciatoie grigie) costa circa 13 200 e non basta; la lunga strada chiara intorno alla carta costa circa 11 500 e basta.

task-chur-best-title = La strada migliore per Coira
task-chur-best-text = Trova una strada da Ginevra a Coira che usi poca energia. Riesci a trovare proprio la migliore?
task-chur-best-teacher = Ottimizzazione, come in JUSThink: la verifica dice al bambino, a parole e con un indicatore, quanto il suo programma è lontano dal migliore possibile; la vista dell'insegnante mostra le cifre.

task-zurich-few-arrows-title = Zurigo con poche frecce
task-zurich-few-arrows-text = Raggiungi Zurigo con al massimo { $max_steps } { $max_steps ->
        [one] carta
       *[other] carte
    }.
task-zurich-few-arrows-teacher = Meno frecce non vuol dire meno energia: archi e scorciatoie fanno risparmiare carte ma costano energia. Discutere quando conta l'una e quando l'altra cosa.

## Il materiale stampato e l'immagine del percorso

print-legend-start = partenza
print-legend-end = arrivo
print-legend-left-map = qui il robot è uscito dalla carta
print-legend-out-of-energy = qui l'energia è finita
print-legend-path = percorso
print-legend-step = passo
print-energy = energia
print-start = Partenza
print-goal = Arrivo
print-budget = Budget
print-name = Nome
print-cut-along-marks = Tagliare lungo i segni
print-page = Pagina { $row }/{ $column }
print-page-label = { $title }: pagina { $page } di { $total }, riga { $row }, colonna { $column } – stampare al 100 %, tagliare lungo i segni
print-assembly-title = Montare la carta
print-assembly-1 = Stampare tutte le pagine al 100 % (disattivare «adatta alla pagina»).
print-assembly-2 = Tagliare ogni pagina lungo i segni agli angoli.
print-assembly-3 = Disporre le pagine secondo i loro numeri: la riga 1 in alto, la colonna 1 a sinistra.
print-assembly-4 = Accostare i bordi senza spazi né sovrapposizioni e fissarli con nastro adesivo sul retro.
print-assembly-5 = Stendere la carta ben piatta e fissarne gli angoli con nastro adesivo.
print-rule-card-title = Come disegnare il tuo programma
print-rule-card-1 = Una sola freccia su ogni carta.
print-rule-card-2 = Disegna la freccia grande, con una punta ben chiara.
print-rule-card-3 = Usa una penna scura.
print-rule-card-4 = Lascia lo spazio di un dito tra le carte.
print-rule-card-5 = Leggi da sinistra a destra, poi dall'alto in basso, come in un libro.
print-rule-card-6 = Solo queste frecce: ↑ ↓ ↱ ↰ ↻ ↺
print-rule-card-7 = Scatta la foto dall'alto, con tutte le carte dentro.
print-blank-cards-caption = Carte: disegna una freccia su ogni carta, poi ritagliale.
print-sheet-template-caption = Foglio del programma: disegna le tue frecce nelle caselle, da sinistra a destra, riga per riga.
print-print-note = stampare al 100 % (senza “adatta alla pagina”)
print-gap-label = un dito
print-rule-must-use = Usa: { $arrows }
print-rule-max-steps = Al massimo { $max_steps } frecce
print-rule-budget = Energia: al massimo { $budget }
print-rule-best = Usa meno energia che puoi.
print-task-number = Compito { $number }
print-start-at = Partenza: { $place }
print-goal-at = Arrivo: { $place }
print-write-on = Disegna il tuo programma sulle carte o su un foglio del programma.
print-task-route = { $map }: { $from } → { $to }
print-teacher-title = Foglio dell'insegnante
print-key-number = N.
print-key-task = Compito e nota
print-key-program = Soluzione
print-key-rules = Regole

## L'app della classe (`hpl serve`): la pagina del gruppo su un telefono, poi le pagine dell'insegnante.
web-join-title = Entrate nel vostro gruppo
web-join-code = Il codice del vostro gruppo
web-join-button = Entrare
web-join-unknown = Nessun gruppo ha questo codice. Controllate di nuovo il codice o chiedete all'insegnante.
web-group-heading = Gruppo { $name }
web-task-heading = Il vostro compito
web-task-start = Partenza: { $place }
web-task-goal = Arrivo: { $place }
web-task-energy = L'energia del robot
web-take-photo = Fotografate le vostre frecce
web-another-photo = Scattate un'altra foto
web-uploading = Invio della foto…
web-reading = Lettura delle vostre frecce…
web-retrying = Tante foto tutte insieme. Nuovo tentativo…
web-upload-failed = La foto non è arrivata intera. Mandatela di nuovo.
web-too-large = Questa foto è troppo grande. Rifatela.
web-not-photo = Questa non è una foto. Fotografate le vostre frecce.
web-no-arrows = Nessuna freccia trovata. Tutto il disegno è nella foto?
web-sideways = La foto è di lato. Tenete il telefono in modo che le frecce puntino in alto e rifatela.
web-busy-table = I quadretti o le righe della tovaglia possono nascondere delle carte. Controllate che ogni carta abbia il suo numero, o mettete le carte su un tavolo a tinta unita.
web-cards-touch = Alcune carte si toccano o si sovrappongono: qualche freccia può mancare. Lasciate lo spazio di un dito tra le carte e rifate la foto.
web-card-without-arrow = Sulla carta con il ? non è stata trovata nessuna freccia. Disegnate la freccia più scura e più grande, poi rifate la foto.
web-card-not-found = La carta con il ? si vede poco sul tavolo, quindi manca la sua freccia. Mettete le carte su un tavolo più scuro e a tinta unita, non all'ombra, poi rifate la foto.
web-read-heading = Che cosa farà il robot
web-arrows-count = { $count ->
    [one] Una freccia
   *[other] { $count } frecce
}
web-unsure = Ridisegnate questa freccia o toccatela per scegliere.
web-ignored = Non è una freccia: non viene contata.
web-tap-to-change = Toccate una freccia per cambiarla.
web-choose-title = Che freccia è?
web-not-an-arrow = Non è una freccia
web-cancel = Annulla
web-try-map = Provate sulla carta
web-run-robot = Fate partire il robot
web-stop = Stop
web-running-step = Passo { $step } di { $steps }
web-stopped = Il robot si è fermato.
web-failed = Qualcosa non ha funzionato con il robot. Chiedete all'insegnante.
web-robot-offline = Il vostro robot non risponde. Chiedete all'insegnante.
web-no-robot = Il vostro gruppo non ha ancora un robot. Chiedete all'insegnante.
web-robot-busy = Il vostro robot si sta ancora muovendo. Premete Stop o aspettate.
web-next-task = Prossimo compito
web-energy = Energia
web-stars = { $stars ->
    [one] Una stella su tre
   *[other] { $stars } stelle su tre
}
web-check-first = Prima controllate le frecce segnate con un punto di domanda.
web-all-tasks-done = Avete finito tutti i compiti!
web-teacher-title = Insegnante
web-board = La classe
web-stop-all = FERMA TUTTI
web-stopped-all = { $count ->
    [one] Un robot fermato.
   *[other] { $count } robot fermati.
}
web-col-group = Gruppo
web-col-code = Codice
web-col-task = Compito
web-col-robot = Robot
web-col-state = Stato
web-col-attempts = Foto
web-col-energy = Energia (strada migliore / gruppo)
web-col-program = Ultimo programma
web-state-none = ancora nessuna foto
web-state-read = letto
web-state-running = in corso
web-state-done = finito
web-state-stopped = fermato
web-state-failed = fallito
web-passed = superato
web-robots = Robot
web-identify = Identificare
web-online = risponde
web-offline = non risponde
web-robot-none = nessun robot
web-pair = Associare
web-assign = Assegnare questo compito
web-assign-all = Assegnare questo compito a tutti i gruppi
web-add-group = Aggiungere un gruppo
web-group-name = Nome
web-group-colour = Colore
web-save = Salvare
web-language = Lingua
web-class-language = Lingua della classe
web-join-sheet = Foglio di accesso (un codice QR per gruppo)
web-join-sheet-title = Scansionate il codice del vostro gruppo
web-progress = Progressi
web-progress-csv = Scaricare i progressi in CSV
web-robot-disagrees = Il robot non ha fatto ciò che il programma prevede: è alla partenza del compito, sulla mappa stampata, ed è calibrato?
web-attempts-csv = Scaricare ogni foto e ogni corsa in CSV (progressi nel tempo)
web-progress-chart-intro = Ogni punto è una corsa del compito: l'energia usata, secondo i minuti dalla prima corsa della classe. Un punto pieno ha superato il compito; la linea tratteggiata è l'energia minima possibile.
web-chart-minutes = minuti
web-chart-energy = energia usata
web-chart-best = energia minima possibile
web-delete-class = Eliminare la classe e le sue foto
web-delete-confirm = Eliminare tutte le foto e i tentativi di questa classe? L'operazione non si può annullare.
web-token-needed = Questa pagina richiede il link per l'insegnante che `hpl serve` ha mostrato all'avvio.
web-colour-red = Rosso
web-colour-blue = Blu
web-colour-green = Verde
web-colour-orange = Arancione
web-colour-purple = Viola
web-colour-yellow = Giallo
web-colour-pink = Rosa
web-colour-brown = Marrone
web-print-centre = Stampa
web-print-tasks = carte dei compiti e foglio dell'insegnante
web-print-cards = carte delle frecce vuote
web-print-sheet = foglio del programma
web-print-rules = carte delle regole
web-print-map-line = la carta della strada
web-print-map-grid = la carta a quadretti
web-print-map-justhink = la carta della Svizzera
