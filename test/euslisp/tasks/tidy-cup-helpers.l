;; Helpers of the kind task scripts load: functions for running the graph, read but never called
;; here (backquote and character syntax included).
(defun underscored (name)
  (map string #'(lambda (c) (if (= c #\-) #\_ c)) name))
(defun action-closure (name args)
  `(lambda-closure nil 0 0 (x) (apply ',name ',args ,@args)))
